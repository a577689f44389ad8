"""Host buffers handed to Dr.Jit: 64-byte aligned and evaluated, so a new frame never changes the kernel.

Two facts of Dr.Jit 1.5's LLVM backend (drjit-core ``src/var.cpp``, ``src/op.cpp``) make
a numpy buffer handed to Mitsuba change the render kernel from frame to frame:

- An array built from numpy memory is *mapped*, not copied, and marked ``unaligned``
  when its address is not a multiple of 64 bytes (the vector width × 4 bytes).
- A gather from an unaligned buffer falls back from one packet gather (a texture's
  4 channels, a mesh's 2 texture coordinates) to single gathers.

numpy aligns to 16 bytes, so whether a frame's buffer lands on a 64-byte boundary is
chance, and each frame's kernel had a different mix of packet and single gathers:
a recompile at almost every frame of an animation (measured on the spectral sea's
fields: 4 kernels in 5 frames at 160×90; 1 after this module). A copy that Dr.Jit
would leave pending is fused into the next kernel too, hence the evaluation.
"""

from __future__ import annotations

import numpy as np

ALIGNMENT = 64
"""Bytes: the alignment Dr.Jit's LLVM backend needs for packet gathers (16 lanes × 4 bytes)."""


def aligned(values) -> np.ndarray:
    """A C-contiguous copy of ``values`` (any shape and dtype) starting on a 64-byte boundary."""
    values = np.ascontiguousarray(values)
    storage = np.empty(values.nbytes + ALIGNMENT, dtype=np.uint8)
    start = (-storage.ctypes.data) % ALIGNMENT
    result = storage[start:start + values.nbytes].view(values.dtype).reshape(values.shape)
    result[...] = values
    return result


def opaque(array_type, values):
    """``array_type(values)`` (e.g. ``mi.Float``, ``mi.TensorXf``) from aligned memory, evaluated now."""
    import drjit as dr

    result = array_type(aligned(values))
    dr.make_opaque(result)
    return result
