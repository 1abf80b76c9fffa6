"""Video and image-folder input, INIT.csv, tracks.csv and the ``wingrom track`` command."""

from __future__ import annotations

import csv
import re
import sys

import cv2
import numpy as np
import pytest

from wingrom.cli import main
from wingrom.errors import FileFormatError, ShapeError, WingromError
from wingrom.vision.render import Appearance, render_clip
from wingrom.vision.video import open_frames, read_init


@pytest.fixture(scope="module")
def clip(small_scene):
    cam, base, d = small_scene
    return render_clip(cam, base, d[:6], Appearance(radius_m=0.008), seed=4)


def _write_folder(folder, frames, names=None):
    folder.mkdir()
    for k, f in enumerate(frames):
        cv2.imwrite(str(folder / (names[k] if names else f"cam_{k + 1}.png")), f)
    return folder


def _write_init(path, truth0, header="marker,u,v"):
    rows = [header] + [f"m{i},{u:.4f},{v:.4f}" for i, (u, v) in enumerate(truth0)]
    path.write_text("\n".join(rows) + "\n")
    return path


def _extra_field(path):
    path.write_text("marker,u,v\nm0,10,20,30\n")
    return path


def _mjpg(path, frames):
    """Write grey ``frames`` as a 50 frames/s MJPG video (colour, as cameras write it)."""
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 50.0, frames.shape[:0:-1])
    for f in frames:
        w.write(cv2.cvtColor(f, cv2.COLOR_GRAY2BGR))
    w.release()
    return path


def test_image_folder_is_read_in_numbered_order(tmp_path, clip):
    frames, _ = clip
    names = ["img_2.png", "img_10.png", "img_1.tif"]  # numeric, not alphabetical, order
    _write_folder(tmp_path / "f", frames[[1, 2, 0]], names)
    src = open_frames(tmp_path / "f")
    assert src.n_frames == 3 and src.shape == frames.shape[1:]
    got = list(src)
    for a, b in zip(got, frames[:3], strict=True):
        assert np.array_equal(a, b)


def test_video_file_roundtrip_and_colour_frames_become_grey(tmp_path, clip):
    frames, _ = clip
    path = _mjpg(tmp_path / "v.avi", frames)
    src = open_frames(path)
    got = list(src)
    assert len(got) == frames.shape[0] and got[0].ndim == 2
    assert np.abs(got[0].astype(int) - frames[0]).mean() < 2.0  # Motion-JPEG is lossy
    assert src.rate == pytest.approx(50.0)


def test_bad_videos_and_folders(tmp_path):
    with pytest.raises(FileFormatError, match="does not exist"):
        open_frames(tmp_path / "none.avi")
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileFormatError, match=r"no \.png"):
        open_frames(tmp_path / "empty")
    bad = tmp_path / "bad.avi"
    bad.write_text("not a video")
    with pytest.raises(FileFormatError, match=r"bad\.avi"):
        open_frames(bad)
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    cv2.imwrite(str(mixed / "a_1.png"), np.zeros((8, 8), np.uint8))
    cv2.imwrite(str(mixed / "a_2.png"), np.zeros((8, 8, 3), np.uint8))
    with pytest.raises(ShapeError, match="colour image in a sequence of grey"):
        list(open_frames(mixed))


def test_init_csv_errors_name_the_file_and_the_problem(tmp_path):
    p = tmp_path / "init.csv"
    p.write_text("marker,u\nm0,1\n")
    with pytest.raises(FileFormatError, match="missing column"):
        read_init(p)
    p.write_text("marker,u,v\n")
    with pytest.raises(FileFormatError, match="no markers"):
        read_init(p)
    p.write_text("marker,u,v\nm0,1,x\n")
    with pytest.raises(FileFormatError, match="line 2: u, v must be numbers"):
        read_init(p)
    p.write_text("marker,u,v\nm0,1,2\nm0,3,4\n")
    with pytest.raises(FileFormatError, match="appears twice"):
        read_init(p)
    p.write_text("marker,u,v\nm0,1,2,3\n")
    with pytest.raises(FileFormatError, match="line 2: 4 fields for the 3 columns"):
        read_init(p)
    p.write_text("marker,u,v,note\nm0,1,2,left tip\n")  # an extra column is ignored
    assert read_init(p)[0] == ["m0"]
    p.write_text("marker,u,v\nm0,500,2\n")
    with pytest.raises(FileFormatError, match="outside the 160 x 120 frame"):
        read_init(p, (120, 160))


def test_cli_track_video_writes_tracks_csv_against_the_truth(tmp_path, clip, capsys):
    frames, truth = clip
    folder = _write_folder(tmp_path / "frames", frames)
    init = _write_init(tmp_path / "init.csv", truth[0])
    out = tmp_path / "out"
    assert (
        main(["track", "--video", str(folder), "--init", str(init), "--out", str(out), "--quiet"])
        == 0
    )
    rows = list(csv.DictReader((out / "tracks.csv").open()))
    assert list(rows[0]) == ["frame", "marker", "u", "v", "status"]
    assert len(rows) == 6 * 4 and {r["status"] for r in rows} == {"ok"}
    for r in rows:
        k, m = int(r["frame"]), int(r["marker"][1:])
        assert abs(float(r["u"]) - truth[k, m, 0]) < 0.1
        assert abs(float(r["v"]) - truth[k, m, 1]) < 0.1
    assert (out / "tracked.avi").stat().st_size > 0
    assert (
        main(
            [
                "track",
                "--video",
                str(folder),
                "--init",
                str(init),
                "--out",
                str(out),
                "--tracker",
                "mosse",
                "--quiet",
            ]
        )
        == 0
    )


def test_cli_track_errors_are_one_line(tmp_path, clip, capsys):
    frames, truth = clip
    folder = _write_folder(tmp_path / "frames", frames[:2])
    init = _write_init(tmp_path / "init.csv", truth[0])
    cases = [
        (["--video", str(folder), "--init", str(init), "--tracker", "sift"], "tracker: unknown"),
        (["--video", str(tmp_path / "no.avi"), "--init", str(init)], "--video"),
        (["--video", str(folder)], "--init"),
        (
            [
                "--video",
                str(folder),
                "--init",
                str(_write_init(tmp_path / "b.csv", truth[0], "id,u,v")),
            ],
            "missing column",
        ),
        (["--video", str(folder), "--init", str(_extra_field(tmp_path / "x.csv"))], "4 fields"),
        (["--video", str(folder), "--init", str(init), "--bits", "20"], "--bits: must be <= 16"),
    ]
    for args, msg in cases:
        assert main(["track", *args, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("wingrom: error:") and msg in err and "\n" not in err


@pytest.mark.parametrize("suffix", [".avi", ".mkv"])
def test_ffv1_video_is_read_back_losslessly(tmp_path, clip, suffix):
    frames, _ = clip
    path = tmp_path / f"v{suffix}"
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 500.0, frames.shape[:0:-1])
    if not w.isOpened():
        pytest.skip("this OpenCV build cannot encode FFV1")
    for f in frames:
        w.write(cv2.cvtColor(f, cv2.COLOR_GRAY2BGR))
    w.release()
    src = open_frames(path)
    got = np.stack(list(src))
    assert got.dtype == np.uint8 and np.array_equal(got, frames)  # lossless, bit for bit
    assert src.rate == pytest.approx(500.0) and src.bits == 8


def _ramp16(top):
    """A 256 x 256 ramp through 0 .. top (every level once when top = 65535)."""
    return np.round(np.linspace(0, top, 256 * 256)).astype(np.uint16).reshape(256, 256)


@pytest.mark.parametrize(("top", "bits"), [(65535, 16), (4095, 12), (1023, 10)])
def test_16_bit_tiff_is_scaled_to_8_bits_not_truncated(tmp_path, top, bits):
    ramp = _ramp16(top)
    (tmp_path / "f").mkdir()
    assert cv2.imwrite(str(tmp_path / "f" / "img_1.tif"), ramp)
    assert cv2.imread(str(tmp_path / "f" / "img_1.tif"), cv2.IMREAD_UNCHANGED).dtype == np.uint16
    src = open_frames(tmp_path / "f")
    assert src.bits == bits  # the smallest depth that holds the first frame
    (got,) = list(src)
    want = np.rint(ramp * (255.0 / (2**bits - 1)))
    assert got.dtype == np.uint8 and np.array_equal(got, want)
    assert got.min() == 0 and got.max() == 255 and np.all(np.diff(got.ravel().astype(int)) >= 0)
    assert not np.array_equal(got, ramp.astype(np.uint8))  # not the low byte


def test_16_bit_frames_above_the_full_scale_are_an_error_not_clipped(tmp_path):
    (tmp_path / "f").mkdir()
    cv2.imwrite(str(tmp_path / "f" / "img_1.tif"), _ramp16(4095))
    cv2.imwrite(str(tmp_path / "f" / "img_2.tif"), _ramp16(5000))
    with pytest.raises(FileFormatError, match=r"img_2\.tif: a sample of 5000 is above the 12-bit"):
        list(open_frames(tmp_path / "f"))
    got = list(open_frames(tmp_path / "f", bits=16))
    assert got[1].max() == round(5000 * 255 / 65535)
    with pytest.raises(WingromError, match="--bits: must be <= 16"):
        open_frames(tmp_path / "f", bits=17)
    (tmp_path / "g").mkdir()
    cv2.imwrite(str(tmp_path / "g" / "img_1.tif"), np.ones((4, 4), np.float32))
    with pytest.raises(FileFormatError, match=r"img_1\.tif: float32 samples"):
        list(open_frames(tmp_path / "g"))


def _cih(path, n, h, w, colour_bit, effective=12, side="Lower", rate=5000):
    rows = {
        "Record Rate(fps)": rate,
        "Shutter Speed(s)": "0.000200",
        "Total Frame": n,
        "Original Total Frame": n,
        "Start Frame": 0,
        "Image Width": w,
        "Image Height": h,
        "Color Type": "Mono",
        "Color Bit": colour_bit,
        "File Format": "MRaw",
        "EffectiveBit Depth": effective,
        "EffectiveBit Side": side,
    }
    text = "#Camera Information Header\n" + "".join(f"{k} : {v}\n" for k, v in rows.items())
    path.write_text(text)
    return path


def _pack12(v):
    """Photron's 12-bit packing: two samples in three bytes, high nibbles first."""
    a, b = v.reshape(-1, 2).astype(np.uint16).T
    return np.stack([a >> 4, ((a & 15) << 4) | (b >> 8), b & 255], axis=1).astype(np.uint8)


def test_photron_recording_12_and_16_bit_tracks_like_its_8_bit_frames(tmp_path, clip, capsys):
    pymraw = pytest.importorskip("pyMRAW", reason="the photron extra (pyMRAW) is not installed")
    frames, truth = clip
    n, h, w = frames.shape
    twelve = np.rint(frames * (4095 / 255)).astype(np.uint16)  # 8 -> 12 bits, exact back
    mraw16, cih16 = pymraw.save_mraw(twelve, str(tmp_path / "r16.cih"), bit_depth=16)
    _, cih8 = pymraw.save_mraw(frames, str(tmp_path / "r8.cih"), bit_depth=8)
    (tmp_path / "r12.mraw").write_bytes(_pack12(twelve).tobytes())
    cih12 = _cih(tmp_path / "r12.cih", n, h, w, 12)
    for header, bits in ((cih16, 12), (cih8, 8), (cih12, 12)):
        src = open_frames(header)
        assert (src.n_frames, src.shape, src.bits) == (n, (h, w), bits)
        assert np.array_equal(np.stack(list(src)), frames), header
    assert open_frames(mraw16).path.suffix == ".cih"  # the .mraw finds its header
    init = tmp_path / "init.csv"
    init.write_text(
        "marker,u,v\n" + "".join(f"m{i},{u},{v}\n" for i, (u, v) in enumerate(truth[0]))
    )
    out = tmp_path / "out"
    assert (
        main(["track", "--video", str(cih12), "--init", str(init), "--out", str(out), "--quiet"])
        == 0
    )
    rows = list(csv.DictReader((out / "tracks.csv").open()))
    assert len(rows) == n * 4 and {r["status"] for r in rows} == {"ok"}
    (tmp_path / "r12.mraw").write_bytes(_pack12(twelve[:2]).tobytes())  # cut short
    with pytest.raises(FileFormatError, match=r"r12\.(cih|mraw)"):
        open_frames(cih12)
    (tmp_path / "r12.mraw").unlink()
    with pytest.raises(FileFormatError, match=r"r12\.cih: its image file r12\.mraw is missing"):
        open_frames(cih12)


def test_photron_without_pymraw_says_which_extra_to_install(tmp_path, monkeypatch):
    header = _cih(tmp_path / "r.cih", 1, 4, 4, 8)
    (tmp_path / "r.mraw").write_bytes(bytes(16))
    monkeypatch.setitem(sys.modules, "pyMRAW", None)  # an import of it fails
    with pytest.raises(FileFormatError, match=r"r\.cih is a Photron recording.*wingrom\[photron\]"):
        open_frames(header)
    with pytest.raises(
        FileFormatError, match=r"lone\.mraw: a Photron \.mraw needs its \.cih or \.cihx"
    ):
        open_frames(_write(tmp_path / "lone.mraw", b"\0" * 16))


def _write(path, data):
    path.write_bytes(data)
    return path


def test_unsupported_files_name_the_path(tmp_path):
    for name, data in (("notes.mp4", b"not a video"), ("x.cine", b"\0" * 64)):
        with pytest.raises(FileFormatError, match=re.escape(name) + ".*cannot be opened"):
            open_frames(_write(tmp_path / name, data))


def test_annotation_and_video_arguments_are_checked(tmp_path, clip):
    from wingrom.vision.aided import TrackResult
    from wingrom.vision.video import annotate, write_annotated

    frames, truth = clip
    r = TrackResult(
        truth[:2], np.zeros((2, 4), np.int8), truth[:2], np.zeros((2, 1)), np.zeros((2, 4))
    )
    for k, scale, msg in ((2, 1, "k: must be <= 1"), (0, 0, "scale: must be >= 1")):
        with pytest.raises(WingromError, match=msg):
            annotate(frames[0], r, k, scale=scale)
    with pytest.raises(ShapeError, match="frame: a colour image"):
        annotate(np.zeros((4, 4, 3), np.uint8), r, 0)
    for kwargs, msg in (
        ({"rate": float("nan")}, "rate: must be finite"),
        ({"every": 0}, "every: must be >= 1"),
        ({"max_frames": 0}, "max_frames: must be >= 1"),
    ):
        with pytest.raises(WingromError, match=msg):
            write_annotated(tmp_path / "a.avi", frames[:2], r, **kwargs)
    assert not (tmp_path / "a.avi").exists()
    with pytest.raises(FileFormatError, match="--video: expected a file or folder path"):
        open_frames(None)


def test_read_ahead_gives_the_decoded_frames_in_order_from_a_thread(tmp_path, clip):
    import threading

    from wingrom.vision.video import read_ahead

    frames, _ = clip
    path = _mjpg(tmp_path / "v.avi", np.concatenate([frames] * 3))
    direct = list(open_frames(path))
    for chunk in (1, 4, 100):
        ahead = list(read_ahead(open_frames(path), chunk=chunk, depth=1))
        assert len(ahead) == len(direct) == 18
        assert all(np.array_equal(a, b) for a, b in zip(ahead, direct, strict=True))
    # stopping early stops the reader and closes the source it reads
    closed = []

    def endless():
        try:
            while True:
                yield frames[0]
        finally:
            closed.append(True)

    it = read_ahead(endless(), chunk=2)
    assert np.array_equal(next(it), frames[0])
    it.close()
    assert closed == [True]
    assert not any(t.name == "wingrom-read-ahead" for t in threading.enumerate())


def test_read_ahead_raises_the_readers_error_after_the_frames_before_it(clip):
    from wingrom.vision.video import read_ahead

    frames, _ = clip

    def broken():
        yield frames[0]
        yield frames[1]
        raise ShapeError("frame 2: size differs from the first frame's")

    got = []
    with pytest.raises(ShapeError, match="frame 2"):
        for f in read_ahead(broken(), chunk=8):
            got.append(f)
    assert len(got) == 2
    with pytest.raises(WingromError, match="chunk"):
        read_ahead(iter(frames), chunk=0)


def test_decode_ahead_gives_the_decoded_frames_from_a_child_process(tmp_path, clip):
    import multiprocessing as mp

    from wingrom.vision import decode_ahead

    frames, _ = clip
    path = _mjpg(tmp_path / "v.avi", np.concatenate([frames] * 3))
    direct = list(open_frames(path))
    for slots in (2, 5, 64):  # a ring smaller and larger than the video
        ahead = list(decode_ahead(open_frames(path), slots=slots))
        assert len(ahead) == len(direct) == 18
        assert all(np.array_equal(a, b) for a, b in zip(ahead, direct, strict=True))
    # stopping early ends the child
    it = decode_ahead(open_frames(path), slots=2)
    assert np.array_equal(next(it), direct[0])
    it.close()
    assert not [p for p in mp.active_children() if p.name == "wingrom-decode"]
    with pytest.raises(WingromError, match="slots"):
        decode_ahead(open_frames(path), slots=1)


def test_decode_ahead_raises_a_decoding_error_after_the_frames_before_it(tmp_path):
    from wingrom.vision import decode_ahead

    for k in range(3):
        cv2.imwrite(str(tmp_path / f"f{k}.png"), np.full((4, 6), 40 * k, np.uint8))
    src = open_frames(tmp_path)
    cv2.imwrite(str(tmp_path / "f2.png"), np.zeros((5, 6), np.uint8))  # changed after opening
    got = []
    with pytest.raises(FileFormatError):
        for f in decode_ahead(src, slots=2):
            got.append(f)
    assert len(got) == 2


def test_decode_ahead_after_opencv_used_its_thread_pool(tmp_path):
    """The parent has run OpenCV with a pool of threads (a blur on a large image) before it
    forks the decoder: the child must still decode every frame. It once waited forever,
    resizing in the child a pool whose threads only the parent has; a fresh interpreter
    makes the pool's state the one this test sets up."""
    import subprocess

    code = (
        "import time, numpy as np, cv2\n"
        "from wingrom.vision import decode_ahead, open_frames\n"
        f"d = {str(tmp_path)!r}\n"
        "for k in range(3):\n"
        "    cv2.imwrite(f'{d}/f{k}.png', np.full((4, 6), 40 * k, np.uint8))\n"
        "cv2.setNumThreads(2)\n"
        "img = np.random.default_rng(0).random((2000, 2000)).astype(np.float32)\n"
        "for _ in range(5):\n"
        "    cv2.GaussianBlur(img, (15, 15), 3)\n"
        "time.sleep(0.5)  # the pool's threads now wait for work\n"
        "print([int(f[0, 0]) for f in decode_ahead(open_frames(d), slots=2)], cv2.getNumThreads())\n"
    )
    try:
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=120
        )
    except subprocess.TimeoutExpired:
        raise AssertionError("decode_ahead never finished after OpenCV ran its pool") from None
    assert out.returncode == 0, out.stderr
    # every frame, in order, and the parent's pool size is back
    assert out.stdout.split() == ["[0,", "40,", "80]", "2"], out.stdout


def test_decode_ahead_child_ends_when_its_parent_is_killed(tmp_path, clip):
    import os
    import signal
    import subprocess
    import time

    frames, _ = clip
    path = _mjpg(tmp_path / "v.avi", np.concatenate([frames] * 20))
    # the parent takes one frame of a ring of 2, so the child waits for a free slot
    code = (
        "import multiprocessing as mp, sys, time\n"
        "from wingrom.vision import decode_ahead, open_frames\n"
        f"it = decode_ahead(open_frames({str(path)!r}), slots=2)\n"
        "next(it)\n"
        "print([p.pid for p in mp.active_children()][0], flush=True)\n"
        "time.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait()
    for _ in range(50):  # the child checks its parent every 0.5 s
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        os.kill(child, signal.SIGKILL)
        raise AssertionError("the decoding child outlived its killed parent")
