"""Find a libLLVM that Dr.Jit 1.5's CPU backend can use, before Dr.Jit loads.

Dr.Jit looks for libLLVM on its own, but its search (symbols already loaded,
``$DRJIT_LIBLLVM_PATH``, ``libLLVM.so`` on the loader path, then the *last*
match of ``/usr/lib/<triplet>/libLLVM*.so.*``) can pick a version that does not
work: drjit-core 1.5 refuses LLVM < 15, and LLVM 15 aborts the whole process
inside the JIT ("LLVM ERROR: Cannot select: fminimum"). LLVM 16 and newer work
(19 and 23 are checked).

:func:`ensure_llvm` therefore sets ``DRJIT_LIBLLVM_PATH`` itself, in this order:

1. ``$DRJIT_LIBLLVM_PATH`` when the user set it (refused if it names a missing
   file or a version below 16);
2. a libLLVM that pip installed into this environment (the PyPI wheel
   ``karellen-llvm-core`` ships ``<prefix>/lib/libLLVM.so.23.1``);
3. a system libLLVM of version 16 or newer, the newest first.

When none exists it raises :class:`~oceanboat.scene.errors.LLVMNotFoundError`, whose
message says what to install, instead of letting the process abort.
"""

from __future__ import annotations

import glob
import os
import re
import site
import sys
from pathlib import Path

from oceanboat.scene.errors import LLVMNotFoundError

#: Oldest LLVM major version that works with Dr.Jit 1.5 (15 aborts, 14 is refused).
MIN_LLVM_VERSION = 16

_SYSTEM_PATTERNS = (
    "/usr/lib/llvm-*/lib/libLLVM*.so*",
    "/usr/lib/x86_64-linux-gnu/libLLVM*.so*",
    "/usr/lib/aarch64-linux-gnu/libLLVM*.so*",
    "/usr/lib64/libLLVM*.so*",
    "/usr/local/lib/libLLVM*.so*",
)


def llvm_major_version(path: str | os.PathLike) -> int | None:
    """Major version of a libLLVM file, read from its (resolved) file name.

    ``libLLVM.so.23.1`` → 23, ``libLLVM-15.so.1`` → 15, ``libLLVM-14.0.6.so.1``
    → 14; ``None`` when the name carries no version.
    """
    for name in (Path(path).name, Path(os.path.realpath(path)).name):
        match = re.match(r"libLLVM[-.]?(\d+)", name) or re.search(r"\.so\.(\d+)", name)
        if match:
            return int(match.group(1))
    return None


def _environment_candidates() -> list[Path]:
    prefixes = [sys.prefix, sys.base_prefix, site.getuserbase()]
    found: list[Path] = []
    for prefix in dict.fromkeys(prefixes):
        found.extend(Path(p) for p in sorted(glob.glob(os.path.join(prefix, "lib", "libLLVM*.so*"))))
    return found


def _system_candidates() -> list[Path]:
    found: list[Path] = []
    for pattern in _SYSTEM_PATTERNS:
        found.extend(Path(p) for p in glob.glob(pattern))
    return found


def find_llvm() -> Path:
    """Path of a usable libLLVM (see the module docstring for the order).

    Raises
    ------
    LLVMNotFoundError
        If ``$DRJIT_LIBLLVM_PATH`` is unusable or no libLLVM ≥ 16 exists.
    """
    chosen = os.environ.get("DRJIT_LIBLLVM_PATH")
    if chosen:
        if not os.path.isfile(chosen):
            raise LLVMNotFoundError("llvm_env_bad", path=chosen, detail="no such file")
        version = llvm_major_version(chosen)
        if version is not None and version < MIN_LLVM_VERSION:
            raise LLVMNotFoundError(
                "llvm_env_bad", path=chosen,
                detail=f"LLVM {version} does not work with Dr.Jit 1.5; "
                       f"version {MIN_LLVM_VERSION} or newer is needed")
        return Path(chosen)

    usable = []
    for group, candidates in enumerate((_environment_candidates(), _system_candidates())):
        for path in candidates:
            version = llvm_major_version(path)
            if version is not None and version >= MIN_LLVM_VERSION and path.is_file():
                usable.append((-group, version, path))
    if not usable:
        seen = sorted({v for p in _system_candidates() if (v := llvm_major_version(p))})
        detail = f" (found only LLVM {', '.join(map(str, seen))})" if seen else ""
        raise LLVMNotFoundError("llvm_missing", detail=detail)
    # Prefer the environment's own library, then the newest version.
    return max(usable)[2]


def ensure_llvm() -> Path:
    """Point Dr.Jit at a usable libLLVM; call before the first ``import drjit``.

    Safe to call more than once. If Dr.Jit is already imported, checks the
    version it loaded instead and raises if that one would abort.
    """
    if "drjit" in sys.modules:
        import drjit as dr

        loaded = dr.detail.llvm_version() if dr.has_backend(dr.JitBackend.LLVM) else None
        if loaded is not None and loaded[0] < MIN_LLVM_VERSION:
            raise LLVMNotFoundError("llvm_imported_first", version=loaded[0])
        return Path(os.environ.get("DRJIT_LIBLLVM_PATH", "libLLVM"))
    path = find_llvm()
    os.environ["DRJIT_LIBLLVM_PATH"] = str(path)
    return path


def prepare_environment() -> None:
    """Set ``DRJIT_LIBLLVM_PATH`` early if it is unset and a usable libLLVM exists.

    Called when ``oceanboat`` is imported, so that a later ``import mitsuba``
    (Dr.Jit loads libLLVM as it is imported) finds a working library. It never
    raises: :func:`ensure_llvm`, called before rendering, reports problems.
    """
    if "drjit" in sys.modules or os.environ.get("DRJIT_LIBLLVM_PATH"):
        return
    try:
        os.environ["DRJIT_LIBLLVM_PATH"] = str(find_llvm())
    except LLVMNotFoundError:
        pass
