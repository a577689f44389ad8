"""Load Mitsuba in a variant, with a working libLLVM and oceanboat's plugins.

Nothing in oceanboat imports Mitsuba at import time; code that renders calls
:func:`load_mitsuba` first. It is idempotent and cheap after the first call.
"""

from __future__ import annotations

from types import ModuleType

from oceanboat.plugins import register
from oceanboat.rendering.llvm import ensure_llvm
from oceanboat.scene.errors import OceanboatError

#: Variants oceanboat supports: the CPU (LLVM) one, and CUDA where a GPU exists.
VARIANTS = ("llvm_ad_rgb", "cuda_ad_rgb")


def load_mitsuba(variant: str = "llvm_ad_rgb") -> ModuleType:
    """Import Mitsuba, set ``variant`` and register oceanboat's plugins.

    Parameters
    ----------
    variant
        One of :data:`VARIANTS`.

    Returns
    -------
    The ``mitsuba`` module, with the variant set.

    Raises
    ------
    LLVMNotFoundError
        For ``llvm_ad_rgb`` when no usable libLLVM exists.
    OceanboatError
        When the variant cannot be set (e.g. ``cuda_ad_rgb`` without a GPU).
    """
    if variant.startswith("llvm"):
        ensure_llvm()
    import mitsuba as mi  # here, not at the top: mitsuba and drjit load in ~1 s and need ensure_llvm first

    if mi.variant() != variant:
        try:
            mi.set_variant(variant)
        except Exception as error:  # Mitsuba raises ImportError/RuntimeError/AttributeError
            raise OceanboatError("variant_missing", variant=variant, detail=str(error)) from None
    register()
    return mi
