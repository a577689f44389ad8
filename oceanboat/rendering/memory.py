"""How much memory a render takes, and where its picture is held so it stays under a bound.

A picture is rendered in bands of rows whose layout is fixed by the width,
height and samples per pixel alone (:func:`oceanboat.rendering.renderer.picture_bands`),
so the bound never changes a pixel: it only decides where the float picture
is held while the bands are written into it —

* in memory (``np.empty``) when the whole estimate fits the bound;
* otherwise in a memory-mapped temporary file (unlinked as soon as it is
  mapped, so nothing is left behind even by SIGKILL): its pages are the
  operating system's to write out and drop, and the process's own memory is
  the bands, the display conversion (done in row chunks) and the 8-bit output.

A bound too small even for that is refused before anything is loaded
(``render.memory_limit`` named, with the size needed).

The figures are measured on the LLVM backend (``benchmarks/bench_memory.py``):
Mitsuba with a loaded scene and its kernels takes about 0.4 GB; a sample in
flight 11–16 bytes (the wavefront's state is not stored per lane by the
megakernel); the rest is picture-sized arrays, float32 per channel.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import mmap
import os
import tempfile
from dataclasses import dataclass

from oceanboat.scene.errors import OceanboatError, ParameterError

#: Most samples traced at once (one Dr.Jit wavefront, about 0.2 GB of state at
#: :data:`LANE_BYTES`); the bands of a picture follow from it and the picture's size alone.
MAX_LANES = 1 << 23
#: Mitsuba, the loaded scene and its compiled kernels [bytes] (measured 0.32–0.46 GB).
BASE_BYTES = 600 * 10**6
#: Memory per sample traced at once [bytes] (measured 11–16 B on LLVM).
LANE_BYTES = 24
#: Film channels beyond RGB with ``render.aovs`` (depth, normal ×3, boat, boat id,
#: slope variance ×2, foam): an upper bound.
AOV_CHANNELS = 9
#: Largest picture [pixels] whose band sensors (each with its film's block) are kept for
#: the next render of an animation; beyond, a band's sensor lives for its band only.
CACHED_SENSOR_PIXELS = 1 << 24
#: Rows converted to display values at a time, in pixels (bounds the temporaries).
CHUNK_PIXELS = 1 << 21
#: Bytes of float temporaries per pixel of a display chunk (measured peak of the AgX view).
CHUNK_BYTES_PER_PIXEL = 96


def machine_memory() -> int:
    """The memory this process may use [bytes]: physical RAM, or a cgroup's limit if lower."""
    total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    for limit_file in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        with contextlib.suppress(OSError, ValueError):
            with open(limit_file) as handle:
                text = handle.read().strip()
            if text.isdigit():
                total = min(total, int(text))
    return total


def limit_bytes(render) -> int:
    """The bound of a render [bytes]: ``render.memory_limit`` GB, or half the machine's (0)."""
    if render.memory_limit > 0:
        return int(render.memory_limit * 1e9)
    return machine_memory() // 2


@dataclass(frozen=True)
class MemoryPlan:
    """Where a render holds its picture, and what it is estimated to take [bytes].

    Attributes
    ----------
    in_memory
        Peak with the float picture held in memory.
    on_disk
        Peak with the float picture memory-mapped from a temporary file.
    picture
        The float picture itself (height × width × channels × 4 bytes; twice
        under ``path`` with AOVs, whose layers come from a second pass).
    limit
        The bound.
    """

    in_memory: int
    on_disk: int
    picture: int
    limit: int

    @property
    def picture_on_disk(self) -> bool:
        """True when the picture must be memory-mapped to stay under the bound."""
        return self.in_memory > self.limit

    @property
    def fits(self) -> bool:
        """True when the render stays under the bound one way or the other."""
        return self.on_disk <= self.limit


def plan(render) -> MemoryPlan:
    """The memory plan of a render of these settings (``scene.render``)."""
    pixels = render.width * render.height
    channels = 3 + (AOV_CHANNELS if render.aovs else 0)
    picture = pixels * channels * 4
    if render.aovs and render.integrator == "path":
        picture += pixels * channels * 4  # the AOV pass's film, beside the radiance's
    lanes = min(MAX_LANES, pixels * render.spp)
    band_pixels = max(1, lanes // max(1, render.spp))
    band = band_pixels * channels * 4 * 3  # the film, its sum over passes, the numpy copy
    chunk = min(pixels, CHUNK_PIXELS) * CHUNK_BYTES_PER_PIXEL
    # The written file: 8-bit RGB plus Pillow's RGBX copy of it, or an EXR's float channels.
    output = pixels * 7 if not render.aovs else pixels * channels * 4
    working = BASE_BYTES + lanes * LANE_BYTES + band + chunk + output
    return MemoryPlan(in_memory=working + picture, on_disk=working, picture=picture,
                      limit=limit_bytes(render))


def gigabytes(count: int) -> str:
    """``count`` bytes as GB with two digits after the point."""
    return f"{count / 1e9:.2f}"


def check(render) -> MemoryPlan:
    """The plan of a render, or :class:`~oceanboat.scene.errors.ParameterError` if none fits the bound."""

    result = plan(render)
    if not result.fits:
        raise ParameterError("render.memory_limit", render.memory_limit, "memory_limit",
                             width=render.width, height=render.height,
                             needed=gigabytes(result.on_disk), limit=gigabytes(result.limit))
    return result


def picture_array(shape: tuple[int, ...], on_disk: bool):
    """An uninitialised float32 array of ``shape``: in memory, or memory-mapped from a temporary file.

    The file (in the temporary folder, ``TMPDIR``) is unlinked as soon as it
    is mapped: the mapping keeps it alive and nothing outlives the process.
    Its pages are written out and dropped by the operating system under
    memory pressure, instead of counting against the process.
    """
    import numpy as np  # here: the scene's validation imports this module, numpy-free

    if not on_disk:
        return np.empty(shape, dtype=np.float32)

    size = math.prod(shape) * 4
    folder = scratch_folder()
    try:
        free = os.statvfs(folder)
        if free.f_bavail * free.f_frsize < size:
            raise OceanboatError("output_dir", path=folder,
                                 detail=f"the picture needs {gigabytes(size)} GB of temporary space")
        handle, path = tempfile.mkstemp(prefix=".oceanboat-picture.", dir=folder)
    except OSError as error:
        raise OceanboatError("output_dir", path=folder, detail=error.strerror) from None
    try:
        os.ftruncate(handle, size)
        array = np.memmap(path, dtype=np.float32, mode="r+", shape=shape)
    finally:
        os.close(handle)
        os.unlink(path)
    return array


def _filesystem_type(folder: str) -> str:
    """The type of the file system ``folder`` lies on (``/proc/mounts``; "" if unknown)."""
    best, kind = "", ""
    with contextlib.suppress(OSError):
        with open("/proc/mounts") as mounts:
            for line in mounts:
                fields = line.split()
                if len(fields) > 2 and (folder == fields[1] or folder.startswith(
                        fields[1].rstrip("/") + "/")) and len(fields[1]) >= len(best):
                    best, kind = fields[1], fields[2]
    return kind


def scratch_folder() -> str:
    """Where a memory-mapped picture goes: ``TMPDIR`` (the temporary folder), unless that lies
    in memory (tmpfs), then the user's cache folder (``XDG_CACHE_HOME`` or ``~/.cache``)/oceanboat."""
    folder = os.path.realpath(tempfile.gettempdir())
    if _filesystem_type(folder) not in ("tmpfs", "ramfs"):
        return folder
    cache = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                         "oceanboat")
    with contextlib.suppress(OSError):
        os.makedirs(cache, exist_ok=True)
        return cache
    return folder


def row_chunks(height: int, width: int) -> list[slice]:
    """Slices of rows of about :data:`CHUNK_PIXELS` pixels each, covering ``height`` rows."""
    rows = max(1, CHUNK_PIXELS // max(1, width))
    return [slice(y, min(height, y + rows)) for y in range(0, height, rows)]


_MS_SYNC = 4  # <sys/mman.h>, Linux


def _mapped(array) -> bool:
    """True if ``array``'s memory is a memory-mapped file (a memmap, or any view of one)."""
    import numpy as np

    node = array
    while node is not None:
        if isinstance(node, np.memmap | mmap.mmap):
            return True
        node = getattr(node, "base", None)
    return False


def release_rows(array, rows: slice) -> None:
    """Write rows ``rows`` of a memory-mapped ``array`` to its file and drop them from memory.

    A no-op for an array in memory. The pages spanning the rows (and the
    parts of neighbouring rows they share) are written out first (``msync``),
    so dropping them (``madvise(MADV_DONTNEED)``) loses nothing: a later read
    faults them in from the file. This is what keeps a memory-mapped picture
    from counting against the process while it is written and read in bands.
    """
    if not _mapped(array) or rows.start >= rows.stop or not hasattr(mmap, "MADV_DONTNEED"):
        return
    first = array[rows.start].__array_interface__["data"][0]
    last = array[rows.stop - 1].__array_interface__["data"][0] + array.strides[0]
    start = first - first % mmap.PAGESIZE
    length = last - start
    libc = ctypes.CDLL(None, use_errno=True)
    address = ctypes.c_void_p(start)
    if libc.msync(address, ctypes.c_size_t(length), _MS_SYNC) == 0:
        libc.madvise(address, ctypes.c_size_t(length), mmap.MADV_DONTNEED)
