"""Video in and out: frames from a video, an image folder or a Photron recording; tracks.csv.

* :func:`open_frames` reads, as 8-bit grey frames,

  - any video OpenCV's ``VideoCapture`` reads (AVI, MKV, MP4, ... with lossless FFV1
    as well as lossy codecs);
  - a folder of numbered PNG/TIFF images (what high-speed cameras write; sorted by the
    number in the file name), 8 or 16 bits per sample;
  - a Photron recording (``.cih`` / ``.cihx`` header beside its ``.mraw``, 8, 12 or 16
    bits) through pyMRAW (the ``photron`` extra: ``pip install 'wingrom[photron]'``).

  Samples of more than 8 bits are scaled by ``255 / (2^bits - 1)`` with ``bits`` the
  recording's depth (the header's effective bit depth; for 16-bit images the smallest
  of 10, 12, 14, 16 bits that holds the first frame, or ``bits=`` given), rounded, never
  truncated: a sample above that full scale is an error naming the file and frame.
* :func:`read_ahead` decodes frames in a reader thread ahead of their consumer (OpenCV
  decodes and converts without holding the GIL, so the decoding overlaps the tracking).
* :func:`read_init` reads ``INIT.csv`` (``marker,u,v``: pixel positions in frame 0).
* :func:`write_tracks` writes ``tracks.csv`` (``frame,marker,u,v,status``; ``u, v``
  empty when lost).
* :func:`write_annotated` writes a video with every marker's measured position and status
  (green ok, orange gated, red lost) and the filter's prediction (a cross);
  :func:`write_preview` a PNG strip of a few annotated frames for a report.

Every file goes through :mod:`wingrom.files` (atomic writes).
"""

from __future__ import annotations

import csv
import io
import os
import queue
import re
import tempfile
import threading
import warnings
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..checks import integer, positive_float
from ..errors import FileFormatError, ShapeError
from ..files import write_text, write_with
from .aided import LOST, STATUS, TrackResult
from .trackers import check_frame

IMAGE_SUFFIXES = (".png", ".tif", ".tiff")
PHOTRON_SUFFIXES = (".cih", ".cihx")
#: depths a 16-bit image's samples are taken to fill (the smallest that holds frame 0)
DEPTHS = (10, 12, 14, 16)
_COLOURS = {0: (60, 200, 60), 1: (0, 160, 255), 2: (40, 40, 230)}  # BGR: ok, gated, lost


@dataclass(frozen=True)
class FrameSource:
    """Grey frames of a video, an image folder or a Photron recording (:func:`open_frames`).

    Attributes
    ----------
    path : Path
        The video file, folder or Photron header (``.cih`` / ``.cihx``).
    n_frames : int
        Number of frames (as the container reports it for a video).
    shape : tuple of int
        ``(height, width)``.
    rate : float or None
        Frame rate if known, frames/s.
    files : tuple of Path
        The image files of a folder (empty otherwise).
    bits : int
        Depth of the recorded samples; frames are scaled from ``2^bits - 1`` to 255.

    Examples
    --------
    >>> import tempfile, pathlib, cv2, numpy as np
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = cv2.imwrite(str(d / "f_001.png"), np.zeros((8, 9), np.uint8))
    >>> open_frames(d).shape
    (8, 9)
    """

    path: Path
    n_frames: int
    shape: tuple[int, int]
    rate: float | None
    files: tuple[Path, ...] = ()
    bits: int = 8

    def __iter__(self) -> Iterator[np.ndarray]:
        """Iterate over the frames (see :meth:`frames`).

        Returns
        -------
        iterator of ndarray of uint8
            The grey frames.

        Examples
        --------
        >>> import tempfile, pathlib, cv2, numpy as np
        >>> d = pathlib.Path(tempfile.mkdtemp())
        >>> _ = cv2.imwrite(str(d / "f_001.png"), np.zeros((8, 9), np.uint8))
        >>> len(list(open_frames(d)))
        1
        """
        return self.frames()

    def frames(self) -> Iterator[np.ndarray]:
        """Iterate over the frames as 8-bit grey images.

        Yields
        ------
        ndarray of uint8, shape (height, width)
            One frame.

        Raises
        ------
        FileFormatError
            If an image cannot be read, or holds samples above the source's full scale.
        ShapeError
            If a frame's size or channel count differs from the first frame's.

        Examples
        --------
        >>> import tempfile, pathlib, cv2, numpy as np
        >>> d = pathlib.Path(tempfile.mkdtemp())
        >>> for k in range(3):
        ...     _ = cv2.imwrite(str(d / f"img_{k}.png"), np.full((8, 9), k, np.uint8))
        >>> [int(f[0, 0]) for f in open_frames(d)]
        [0, 1, 2]
        """
        if self.files:
            yield from _folder_frames(self.files, self.shape, self.bits)
            return
        if self.path.suffix.lower() in PHOTRON_SUFFIXES:
            images, _ = _photron(self.path)
            for k in range(images.shape[0]):
                yield _grey(images[k], self.shape, f"{self.path}: frame {k}", self.bits)
            return
        cap = cv2.VideoCapture(str(self.path))
        try:
            k = 0
            while True:
                ok, f = cap.read()
                if not ok:
                    break
                yield _grey(f, self.shape, f"{self.path}: frame {k}", self.bits)
                k += 1
        finally:
            cap.release()


def _grey(f: np.ndarray, shape: tuple[int, int], where: str, bits: int = 8) -> np.ndarray:
    if f.dtype not in (np.uint8, np.uint16):
        raise FileFormatError(
            f"{where}: {f.dtype} samples; wingrom reads 8- or 16-bit integer frames "
            "(convert the images first)"
        )
    if f.ndim == 3:
        f = cv2.cvtColor(f, cv2.COLOR_BGR2GRAY if f.shape[2] == 3 else cv2.COLOR_BGRA2GRAY)
    if f.shape != shape:
        raise ShapeError(
            f"{where}: size {f.shape[1]} x {f.shape[0]} differs from the first frame's"
        )
    if f.dtype == np.uint8 and bits == 8:
        return f
    top = int(f.max())
    if top > 2**bits - 1:
        raise FileFormatError(
            f"{where}: a sample of {top} is above the {bits}-bit full scale taken for this "
            "recording; give its depth (open_frames(..., bits=16), wingrom track --bits 16)"
        )
    # rounded to the nearest 8-bit level: the scale maps 2^bits - 1 to 255, nothing clips
    return cv2.convertScaleAbs(f, alpha=255.0 / (2**bits - 1))


def _depth(f: np.ndarray, bits: int | None, where: str) -> int:
    """The sample depth of a source whose first frame is ``f``."""
    native = 8 if f.dtype == np.uint8 else 16
    if bits is not None:
        if f.dtype == np.uint8 and bits != 8:
            raise FileFormatError(f"--bits: {where} holds 8-bit samples, got {bits}")
        return bits
    if native == 8:
        return 8
    top = int(f.max())
    return next(b for b in DEPTHS if top <= 2**b - 1)


def _folder_frames(
    files: Sequence[Path], shape: tuple[int, int], bits: int = 8
) -> Iterator[np.ndarray]:
    channels = None
    for p in files:
        f = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
        if f is None:
            raise FileFormatError(f"{p}: cannot read the image (corrupt or not PNG/TIFF)")
        c = 1 if f.ndim == 2 else f.shape[2]
        if channels is None:
            channels = c
        elif c != channels:
            kind = {1: "grey", 3: "colour", 4: "colour + alpha"}
            raise ShapeError(
                f"{p}: a {kind.get(c, str(c) + '-channel')} image in a sequence of "
                f"{kind.get(channels, str(channels) + '-channel')} images; give one kind"
            )
        yield _grey(f, shape, str(p), bits)


def _number(p: Path) -> tuple[int, str]:
    nums = re.findall(r"\d+", p.stem)
    return (int(nums[-1]) if nums else -1, p.name)


def _photron(header: Path) -> tuple[np.ndarray, dict[str, Any]]:
    """Frames ``(N, h, w)`` (memory-mapped where pyMRAW can) and header of a recording."""
    try:
        import pyMRAW
    except ImportError:
        raise FileFormatError(
            f"--video: {header} is a Photron recording; reading it needs pyMRAW "
            "(pip install 'wingrom[photron]')"
        ) from None
    mraw = header.with_suffix(".mraw")
    if not mraw.exists():
        raise FileFormatError(f"--video: {header}: its image file {mraw.name} is missing")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pyMRAW warns about every depth but 12 bits
            images, cih = pyMRAW.load_video(str(header))
    except Exception as exc:  # pyMRAW raises bare Exceptions and numpy/XML errors
        raise FileFormatError(
            f"--video: {header}: not a Photron recording pyMRAW reads ({exc})"
        ) from None
    n, h, w = (cih.get(k) for k in ("Total Frame", "Image Height", "Image Width"))
    if images.shape != (n, h, w) or mraw.stat().st_size * 8 < n * h * w * cih["Color Bit"]:
        raise FileFormatError(
            f"--video: {mraw}: shorter than the {n} frames of {w} x {h} its header declares"
        )
    return images, cih


def _photron_bits(cih: dict[str, Any]) -> int:
    colour = int(cih["Color Bit"])
    effective = int(cih.get("EffectiveBit Depth", colour))
    lower = str(cih.get("EffectiveBit Side", "Lower")).lower() == "lower"
    # 12 bits in a 16-bit word: at the low end the samples stop at 4095, at the high end
    # they fill the word
    return effective if (colour == 16 and lower and 8 <= effective < 16) else colour


def open_frames(path: str | Path, *, bits: int | None = None) -> FrameSource:
    """Open a video file, a folder of numbered PNG/TIFF images or a Photron recording.

    Parameters
    ----------
    path : str or Path
        A video (anything OpenCV's ``VideoCapture`` decodes), a folder of images, or a
        Photron ``.cih`` / ``.cihx`` header (or its ``.mraw``).
    bits : int or None
        Depth of 16-bit samples (9-16): frames are scaled from ``2^bits - 1`` to 255.
        ``None``: the header's for a Photron recording, the smallest of 10, 12, 14, 16
        bits that holds the first frame for 16-bit images.

    Returns
    -------
    FrameSource
        Iterable of grey frames with their count, size, rate and depth.

    Raises
    ------
    FileFormatError
        If the path is not a path or does not exist, the video cannot be decoded or has
        no frames, the folder holds no PNG/TIFF images, a Photron recording cannot be
        read (or pyMRAW is missing), or ``bits`` does not fit the samples.

    Examples
    --------
    >>> open_frames("/nonexistent.avi")
    Traceback (most recent call last):
    ...
    wingrom.errors.FileFormatError: --video: '/nonexistent.avi' does not exist
    """
    if not isinstance(path, (str, os.PathLike)):
        raise FileFormatError(f"--video: expected a file or folder path, got {path!r}")
    p = Path(path)
    if bits is not None:
        bits = integer(bits, "--bits", low=8, high=16)
    if not p.exists():
        raise FileFormatError(f"--video: {str(p)!r} does not exist")
    if p.is_dir():
        files = sorted((f for f in p.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES), key=_number)
        if not files:
            raise FileFormatError(
                f"--video: folder {str(p)!r} holds no .png/.tif/.tiff images; give a video "
                "file or a folder of numbered images"
            )
        f0 = cv2.imread(str(files[0]), cv2.IMREAD_UNCHANGED)
        if f0 is None:
            raise FileFormatError(f"{files[0]}: cannot read the image (corrupt or not PNG/TIFF)")
        depth = _depth(f0, bits, str(files[0]))
        return FrameSource(p, len(files), f0.shape[:2], None, tuple(files), depth)
    if p.suffix.lower() == ".mraw":
        heads = [p.with_suffix(s) for s in PHOTRON_SUFFIXES if p.with_suffix(s).exists()]
        if not heads:
            raise FileFormatError(
                f"--video: {p}: a Photron .mraw needs its .cih or .cihx header beside it"
            )
        p = heads[0]
    if p.suffix.lower() in PHOTRON_SUFFIXES:
        images, cih = _photron(p)
        depth = _photron_bits(cih) if bits is None else bits
        if images.shape[0] == 0:
            raise FileFormatError(f"--video: {p} has no frames")
        _grey(images[0], images.shape[1:], f"{p}: frame 0", depth)  # checks the depth
        rate = float(cih.get("Record Rate(fps)", 0)) or None
        return FrameSource(p, images.shape[0], images.shape[1:], rate, (), depth)
    cap = cv2.VideoCapture(str(p))
    try:
        if not cap.isOpened():
            raise FileFormatError(
                f"--video: {str(p)!r} cannot be opened as a video (unknown format or corrupt); "
                "give a video OpenCV reads, a folder of PNG/TIFF images or a Photron .cih"
            )
        ok, f0 = cap.read()
        if not ok or f0 is None:
            raise FileFormatError(f"--video: {str(p)!r} has no frames (empty or corrupt)")
        rate = float(cap.get(cv2.CAP_PROP_FPS)) or None
        n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    finally:
        cap.release()
    depth = _depth(f0, bits, str(p))
    return FrameSource(p, max(n, 1), f0.shape[:2], rate, (), depth)


def read_ahead(
    frames: Iterable[np.ndarray], *, chunk: int = 32, depth: int = 2
) -> Iterator[np.ndarray]:
    """The frames of ``frames``, produced by a reader thread up to ``chunk * depth`` ahead.

    The thread iterates ``frames`` (e.g. a :class:`FrameSource`, which decodes) and hands
    over lists of ``chunk`` frames through a queue of ``depth`` lists: OpenCV decodes and
    converts without holding the GIL, so the decoding runs beside the consumer, and
    handing over lists rather than single frames keeps the two threads from contending
    for the GIL at every frame. An error raised while reading is raised by this iterator
    at the frame where it happened; stopping early (``close``, ``break``) stops the
    thread and closes ``frames``.

    Parameters
    ----------
    frames : iterable of ndarray
        The frames (their order is kept).
    chunk : int
        Frames per hand-over, at least 1.
    depth : int
        Hand-overs queued at most, at least 1 (memory: about ``(depth + 2) * chunk``
        frames).

    Returns
    -------
    iterator of ndarray
        The frames of ``frames`` in order (the thread starts at the first ``next``).

    Raises
    ------
    WingromError
        For a ``chunk`` or ``depth`` below 1.

    Examples
    --------
    >>> import numpy as np
    >>> frames = (np.full((2, 2), k, np.uint8) for k in range(5))
    >>> [int(f[0, 0]) for f in read_ahead(frames, chunk=2)]
    [0, 1, 2, 3, 4]
    """
    chunk = integer(chunk, "chunk", low=1)
    depth = integer(depth, "depth", low=1)
    return _read_ahead(iter(frames), chunk, depth)


_END = object()


def _read_ahead(it: Iterator[np.ndarray], chunk: int, depth: int) -> Iterator[np.ndarray]:
    q: queue.Queue = queue.Queue(depth)
    stop = threading.Event()

    def _put(item: Any) -> bool:
        while not stop.is_set():
            try:
                q.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def _work() -> None:
        batch: list[np.ndarray] = []
        try:
            for f in it:
                batch.append(f)
                if len(batch) == chunk:
                    if not _put(batch):
                        return
                    batch = []
            if batch and not _put(batch):
                return
            _put(_END)
        except BaseException as exc:  # handed to the consumer, raised there
            _put([batch, exc])
        finally:
            close = getattr(it, "close", None)
            if close is not None:
                close()

    th = threading.Thread(target=_work, name="wingrom-read-ahead", daemon=True)
    th.start()
    try:
        while True:
            item = q.get()
            if item is _END:
                return
            if item and isinstance(item[-1], BaseException):
                yield from item[0]
                raise item[-1]
            yield from item
    finally:
        stop.set()
        th.join()


def decode_ahead(frames: FrameSource, *, slots: int = 64) -> Iterator[np.ndarray]:
    """The frames of ``frames``, decoded by a child process into shared memory.

    A reader thread (:func:`read_ahead`) overlaps decoding with the consumer only while
    the consumer leaves the GIL free: OpenCV's ``VideoCapture.read`` has to take it back
    after every frame, and a consumer that runs Python (a tracker) keeps it for up to a
    switch interval each time (docs/experiment.md, the campaign's speed). A forked child that
    decodes into a ring of ``slots`` shared-memory frames does not share the GIL, so
    decoding runs on the other core; the consumer pays one copy per frame. Where a child
    cannot be forked (no ``fork`` start method, or inside a daemonic worker such as a
    Dask worker process), the reader thread is used instead. An error while decoding is
    raised here as :class:`~wingrom.errors.FileFormatError` after the frames decoded
    before it; stopping early (``close``, ``break``) ends the child.

    Parameters
    ----------
    frames : FrameSource
        From :func:`open_frames` (its ``shape`` fixes the frame size).
    slots : int
        Frames in the shared ring, at least 2 (memory: ``slots`` frames).

    Returns
    -------
    iterator of ndarray
        The grey frames in order, each a private copy.

    Raises
    ------
    WingromError
        For ``slots`` below 2.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from pathlib import Path
    >>> d = Path(tempfile.mkdtemp())
    >>> for k in range(3):
    ...     _ = cv2.imwrite(str(d / f"f{k}.png"), np.full((4, 6), 40 * k, np.uint8))
    >>> [int(f[0, 0]) for f in decode_ahead(open_frames(d), slots=2)]
    [0, 40, 80]
    """
    slots = integer(slots, "slots", low=2)
    return _decode_ahead(frames, slots)


def _decode_child(
    frames: FrameSource, ring: np.ndarray, parent: int, free: Any, ready: Any
) -> None:
    """Child of :func:`decode_ahead`: decode into the inherited ring, announce each slot.

    The ring is the parent's shared mapping, inherited through ``fork``. The child ends by
    itself when the parent is gone (``kill -9`` of the parent leaves no decoder behind).
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops the child
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler
    # OpenCV's thread pool must not be touched here: the parent forked with it set to one
    # thread (sequential, no pool), and resizing the pool of a forked child waits forever on
    # the condition variables of the parent's pool threads, which the child does not have
    try:
        for f in frames:
            while True:
                try:
                    k = free.get(timeout=0.5)
                    break
                except queue.Empty:
                    if os.getppid() != parent:
                        ready.cancel_join_thread()  # nobody reads them any more
                        return
            ring[k] = f
            ready.put(k)
        ready.put(None)
    except Exception as exc:  # handed to the parent, raised there
        ready.put(("error", str(exc)))


def _decode_ahead(frames: FrameSource, slots: int) -> Iterator[np.ndarray]:
    import multiprocessing as mp
    from multiprocessing import shared_memory

    if "fork" not in mp.get_all_start_methods() or mp.current_process().daemon:
        yield from read_ahead(frames)
        return
    ctx = mp.get_context("fork")
    shm = shared_memory.SharedMemory(create=True, size=slots * int(np.prod(frames.shape)))
    ring = np.ndarray((slots, *frames.shape), np.uint8, buffer=shm.buf)
    free, ready = ctx.Queue(), ctx.Queue()
    for k in range(slots):
        free.put(k)
    child = ctx.Process(
        target=_decode_child,
        args=(frames, ring, os.getpid(), free, ready),
        name="wingrom-decode",
        daemon=True,
    )
    # the child inherits OpenCV's thread pool without its threads (fork copies only the
    # calling thread): with one thread OpenCV runs sequentially and never uses the pool
    # (cv2.setNumThreads), so the child is forked in that state and the parent's pool is
    # restored at once
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        child.start()
    finally:
        cv2.setNumThreads(threads)
    try:
        while True:
            try:
                k = ready.get(timeout=1.0)
            except queue.Empty:
                if child.is_alive():
                    continue
                raise FileFormatError(
                    f"--video: {str(frames.path)!r}: the decoding process ended early "
                    f"(exit code {child.exitcode})"
                ) from None
            if k is None:
                return
            if isinstance(k, tuple):
                raise FileFormatError(k[1])
            f = ring[k].copy()
            free.put(k)
            yield f
    finally:
        ring = None  # the view must go before the mapping closes
        child.join(0.5)  # a child that sent its last frame is exiting
        if child.is_alive():
            child.terminate()
        child.join(5)
        shm.close()
        shm.unlink()


def read_init(
    path: str | Path, shape: tuple[int, int] | None = None
) -> tuple[list[str], np.ndarray]:
    """Marker names and frame-0 pixel positions from a CSV with columns ``marker,u,v``.

    Parameters
    ----------
    path : str or Path
        The CSV file (header row required; other columns are ignored).
    shape : tuple of int or None
        ``(height, width)`` of the frames: positions outside are an error.

    Returns
    -------
    names : list of str
        Marker names in file order.
    positions : ndarray, shape (n, 2)
        ``(u, v)`` per marker.

    Raises
    ------
    FileFormatError
        If the file cannot be read, lacks a column, has no rows, a row with more fields
        than the header, a non-numeric or duplicate entry, or a marker outside the frame.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "init.csv"
    >>> _ = p.write_text("marker,u,v\\nle_1,10.5,20\\n")
    >>> read_init(p)
    (['le_1'], array([[10.5, 20. ]]))
    >>> _ = p.write_text("marker,x\\nle_1,3\\n")
    >>> read_init(p)
    Traceback (most recent call last):
    ...
    wingrom.errors.FileFormatError: --init ...: missing column(s) u, v; need marker,u,v
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise FileFormatError(f"--init {p}: cannot read the file ({exc})") from exc
    rows = list(csv.DictReader(io.StringIO(text)))
    header = [h.strip() for h in (csv.reader(io.StringIO(text)).__next__() if text.strip() else [])]
    missing = [c for c in ("marker", "u", "v") if c not in header]
    if missing:
        raise FileFormatError(
            f"--init {p}: missing column(s) {', '.join(missing)}; need marker,u,v"
        )
    if not rows:
        raise FileFormatError(f"--init {p}: no markers (only a header); add one row per marker")
    names, pos = [], []
    for i, r in enumerate(rows, start=2):
        if None in r:  # csv.DictReader keeps the fields beyond the header under None
            raise FileFormatError(
                f"--init {p}: line {i}: {len(header) + len(r[None])} fields for the "
                f"{len(header)} columns of the header; one value per column"
            )
        r = {(k or "").strip(): (v or "").strip() for k, v in r.items()}
        try:
            u, v = float(r["u"]), float(r["v"])
        except ValueError:
            raise FileFormatError(f"--init {p}: line {i}: u, v must be numbers") from None
        if not (np.isfinite(u) and np.isfinite(v)):
            raise FileFormatError(f"--init {p}: line {i}: u, v must be finite")
        if not r["marker"]:
            raise FileFormatError(f"--init {p}: line {i}: empty marker name")
        if r["marker"] in names:
            raise FileFormatError(f"--init {p}: line {i}: marker {r['marker']!r} appears twice")
        if shape is not None:
            h, w = shape
            if not (0 <= u <= w - 1 and 0 <= v <= h - 1):
                raise FileFormatError(
                    f"--init {p}: line {i}: marker {r['marker']!r} at ({u:g}, {v:g}) is outside "
                    f"the {w} x {h} frame"
                )
        names.append(r["marker"])
        pos.append((u, v))
    return names, np.array(pos)


def tracks_csv(result: TrackResult, names: Sequence[str]) -> str:
    """``tracks.csv`` text: ``frame,marker,u,v,status``, ``u, v`` empty when lost.

    Parameters
    ----------
    result : TrackResult
        From :func:`~wingrom.vision.aided.track`.
    names : sequence of str
        Marker names (column ``marker``).

    Returns
    -------
    str
        The CSV text.

    Raises
    ------
    ShapeError
        If the number of names differs from the number of markers.

    Examples
    --------
    >>> import numpy as np
    >>> from wingrom.vision.aided import TrackResult
    >>> r = TrackResult(np.array([[[1.0, 2.0], [np.nan, np.nan]]]), np.array([[0, 2]], np.int8),
    ...                 np.zeros((1, 2, 2)), np.zeros((1, 1)), np.zeros((1, 2)))
    >>> print(tracks_csv(r, ["a", "b"]), end="")
    frame,marker,u,v,status
    0,a,1.0000,2.0000,ok
    0,b,,,lost
    """
    N, n = result.status.shape
    if len(names) != n:
        raise ShapeError(f"names: {len(names)} names for {n} markers")
    lines = ["frame,marker,u,v,status"]
    for k in range(N):
        for m in range(n):
            s = int(result.status[k, m])
            if s == LOST:
                lines.append(f"{k},{names[m]},,,lost")
            else:
                u, v = result.positions[k, m]
                lines.append(f"{k},{names[m]},{u:.4f},{v:.4f},{STATUS[s]}")
    return "\n".join(lines) + "\n"


def write_tracks(path: str | Path, result: TrackResult, names: Sequence[str]) -> Path:
    """Write ``tracks.csv`` (see :func:`tracks_csv`) atomically.

    Parameters
    ----------
    path : str or Path
        Output file.
    result : TrackResult
        The tracking result.
    names : sequence of str
        Marker names.

    Returns
    -------
    Path
        The file.

    Raises
    ------
    FileFormatError
        If the file cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from wingrom.vision.aided import TrackResult
    >>> r = TrackResult(np.ones((1, 1, 2)), np.zeros((1, 1), np.int8), np.ones((1, 1, 2)),
    ...                 np.zeros((1, 1)), np.zeros((1, 1)))
    >>> write_tracks(pathlib.Path(tempfile.mkdtemp()) / "tracks.csv", r, ["m"]).name
    'tracks.csv'
    """
    return write_text(path, tracks_csv(result, names))


def annotate(frame: np.ndarray, result: TrackResult, k: int, *, scale: int = 1) -> np.ndarray:
    """A colour copy of ``frame`` with frame ``k``'s markers, statuses and predictions.

    Parameters
    ----------
    frame : ndarray of uint8, shape (height, width)
        The grey frame ``k``.
    result : TrackResult
        The tracking result.
    k : int
        Frame index.
    scale : int
        Integer magnification (nearest neighbour) for small markers.

    Returns
    -------
    ndarray of uint8, shape (scale height, scale width, 3)
        BGR image: a circle per measured marker (green ok, orange gated), a red square
        where a marker is lost, a white cross at each prediction.

    Raises
    ------
    ShapeError
        For a frame that is not 8-bit grey.
    WingromError
        For a ``k`` outside the result's frames or a ``scale`` below 1.

    Examples
    --------
    >>> import numpy as np
    >>> from wingrom.vision.aided import TrackResult
    >>> r = TrackResult(np.full((1, 1, 2), 5.0), np.zeros((1, 1), np.int8),
    ...                 np.full((1, 1, 2), 5.0), np.zeros((1, 1)), np.zeros((1, 1)))
    >>> annotate(np.zeros((10, 12), np.uint8), r, 0, scale=2).shape
    (20, 24, 3)
    """
    frame = check_frame(frame)
    k = integer(k, "k", low=0, high=result.status.shape[0] - 1)
    scale = integer(scale, "scale", low=1)
    img = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
    if scale > 1:
        img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    sh = 4  # fixed-point bits: sub-pixel drawing
    f = float(scale * (1 << sh))
    for m in range(result.status.shape[1]):
        s = int(result.status[k, m])
        pu, pv = result.predicted[k, m]
        if np.isfinite(pu) and np.isfinite(pv):
            q = (round(pu * scale), round(pv * scale))
            cv2.drawMarker(img, q, (255, 255, 255), cv2.MARKER_CROSS, 6 * scale, 1)
        if s == LOST:
            if np.isfinite(pu) and np.isfinite(pv):
                q = (round(pu * scale), round(pv * scale))
                r = 5 * scale
                cv2.rectangle(img, (q[0] - r, q[1] - r), (q[0] + r, q[1] + r), _COLOURS[LOST], 1)
            continue
        u, v = result.positions[k, m]
        cv2.circle(img, (round(u * f), round(v * f)), int(5 * f), _COLOURS[s], 1, cv2.LINE_AA, sh)
    return img


def write_annotated(
    path: str | Path,
    frames: Any,
    result: TrackResult,
    *,
    rate: float = 25.0,
    every: int = 1,
    max_frames: int | None = None,
) -> Path:
    """Write the annotated video (Motion-JPEG in an ``.avi`` container) atomically.

    Parameters
    ----------
    path : str or Path
        Output file (``.avi``).
    frames : iterable of ndarray of uint8
        The grey frames the result was computed on, in order.
    result : TrackResult
        The tracking result.
    rate : float
        Playback rate of the file, frames/s.
    every : int
        Keep every ``every``-th frame.
    max_frames : int or None
        Stop after writing this many frames.

    Returns
    -------
    Path
        The file.

    Raises
    ------
    FileFormatError
        If the video cannot be encoded or written.
    WingromError
        For a ``rate`` that is not a positive number, or ``every`` or ``max_frames``
        below 1.

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from wingrom.vision.aided import TrackResult
    >>> r = TrackResult(np.full((2, 1, 2), 5.0), np.zeros((2, 1), np.int8),
    ...                 np.full((2, 1, 2), 5.0), np.zeros((2, 1)), np.zeros((2, 1)))
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "tracked.avi"
    >>> write_annotated(out, [np.zeros((16, 16), np.uint8)] * 2, r).name
    'tracked.avi'
    """
    rate = positive_float(rate, "rate")
    every = integer(every, "every", low=1)
    if max_frames is not None:
        max_frames = integer(max_frames, "max_frames", low=1)
    target = Path(path)
    with tempfile.TemporaryDirectory() as tmp:
        tmp_file = Path(tmp) / ("video" + (target.suffix or ".avi"))
        writer = None
        written = 0
        try:
            for k, frame in enumerate(frames):
                if k >= result.status.shape[0] or (
                    max_frames is not None and written >= max_frames
                ):
                    break
                if k % every:
                    continue
                img = annotate(frame, result, k)
                if writer is None:
                    h, w = img.shape[:2]
                    writer = cv2.VideoWriter(
                        str(tmp_file), cv2.VideoWriter_fourcc(*"MJPG"), float(rate), (w, h)
                    )
                    if not writer.isOpened():
                        raise FileFormatError(f"{target}: OpenCV cannot encode Motion-JPEG video")
                writer.write(img)
                written += 1
        finally:
            if writer is not None:
                writer.release()
        if not tmp_file.exists():
            raise FileFormatError(f"{target}: no frames to write")
        data = tmp_file.read_bytes()
    return write_with(target, lambda fh: fh.write(data))


def write_preview(
    path: str | Path,
    frames: Sequence[np.ndarray],
    result: TrackResult,
    picks: Sequence[int],
    *,
    crop: tuple[int, int, int, int] | None = None,
    scale: int = 2,
) -> Path:
    """A PNG strip of annotated frames ``picks`` (for a report), written atomically.

    Parameters
    ----------
    path : str or Path
        Output ``.png``.
    frames : sequence of ndarray of uint8
        The grey frames ``picks`` (in the same order).
    result : TrackResult
        The tracking result.
    picks : sequence of int
        Frame indices.
    crop : tuple of int or None
        ``(u0, v0, u1, v1)`` region to show, px.
    scale : int
        Magnification.

    Returns
    -------
    Path
        The file.

    Raises
    ------
    ShapeError
        If ``frames`` and ``picks`` differ in length.

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from wingrom.vision.aided import TrackResult
    >>> r = TrackResult(np.full((1, 1, 2), 5.0), np.zeros((1, 1), np.int8),
    ...                 np.full((1, 1, 2), 5.0), np.zeros((1, 1)), np.zeros((1, 1)))
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "p.png"
    >>> write_preview(out, [np.zeros((16, 16), np.uint8)], r, [0]).name
    'p.png'
    """
    if len(frames) != len(picks):
        raise ShapeError(f"frames: {len(frames)} frames for {len(picks)} picks")
    tiles = []
    for f, k in zip(frames, picks, strict=True):
        img = annotate(f, result, k, scale=scale)
        if crop is not None:
            u0, v0, u1, v1 = (c * scale for c in crop)
            img = img[v0:v1, u0:u1]
        cv2.putText(img, f"frame {k}", (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1)
        tiles.append(img)
    strip = np.vstack(tiles)
    ok, buf = cv2.imencode(".png", strip)
    if not ok:  # pragma: no cover - PNG encoding of a uint8 image does not fail
        raise FileFormatError(f"{path}: PNG encoding failed")
    return write_with(path, lambda fh: fh.write(buf.tobytes()))


__all__ = [
    "FrameSource",
    "annotate",
    "open_frames",
    "read_ahead",
    "read_init",
    "tracks_csv",
    "write_annotated",
    "write_preview",
    "write_tracks",
]
