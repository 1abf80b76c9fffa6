"""Numbers in README and docs equal the results files that produced them (scripts/docs_numbers.py)."""

import importlib.util
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("docs_numbers", ROOT / "scripts" / "docs_numbers.py")
docs_numbers = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(docs_numbers)


def test_every_documented_number_matches_its_results_file():
    assert docs_numbers.check(docs_numbers.documents()) == []


def test_documents_carry_numbers_from_files():
    spans = sum(
        len(docs_numbers.SPAN.findall(p.read_text(encoding="utf-8")))
        for p in docs_numbers.documents()
    )
    assert spans >= 10


def test_a_planted_stale_number_fails(tmp_path):
    (tmp_path / "docs").mkdir()
    results = tmp_path / "results"
    results.mkdir()
    (results / "r.json").write_text(json.dumps({"a": {"b": [0.5, 2.25]}, "t": 1.0, "u": [[1, 2]]}))
    readme = tmp_path / "README.md"
    readme.write_text(
        "fast: <!--#r.json:a.b.1:.1f-->2.2<!--/#--> s, "
        "share <!--#r.json:a.b.0:*100:.0f-->50<!--/#--> %, "
        "<!--#r.json:u:len-->1<!--/#--> unstable\n"
    )
    # 2.25 shows as 2.2 (round half to even), 0.5 as 50 %: both current
    assert docs_numbers.check([readme], results) == []
    # plant a stale number in a copy of the real README too
    real = tmp_path / "README_copy.md"
    shutil.copy(ROOT / "README.md", real)
    text = real.read_text(encoding="utf-8")
    m = docs_numbers.SPAN.search(text)
    assert m is not None, "README carries no number from a results file"
    stale = text[: m.start("text")] + "999999" + text[m.end("text") :]
    real.write_text(stale, encoding="utf-8")
    problems = docs_numbers.check([real])
    assert len(problems) == 1 and "999999 !=" in problems[0]
    # and --write mends it
    docs_numbers.check([real], write=True)
    assert docs_numbers.check([real]) == []


def test_an_unknown_key_is_reported(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    (results / "r.json").write_text("{}")
    doc = tmp_path / "a.md"
    doc.write_text("<!--#r.json:nope:.1f-->1<!--/#--> <!--#gone.json:x:.1f-->1<!--/#-->")
    problems = docs_numbers.check([doc], results)
    assert len(problems) == 2 and "no 'nope'" in problems[0] and "gone.json" in problems[1]


def test_every_results_file_records_how_it_was_made():
    """Commit, date, command and cores in every results file a number may come from."""
    missing = {}
    for path in sorted(docs_numbers.RESULTS.glob("*.json")):
        data = json.loads(path.read_text(encoding="utf-8"))
        machine = data.get("machine") if isinstance(data.get("machine"), dict) else {}
        keys = [k for k in ("commit", "date", "command") if not data.get(k)]
        if not (data.get("cores") or machine.get("cores")):
            keys.append("cores")
        if keys:
            missing[path.name] = keys
    assert missing == {}
