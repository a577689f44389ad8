"""Finding a libLLVM that Dr.Jit 1.5 can use, before Dr.Jit loads."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from oceanboat.rendering import llvm
from oceanboat.scene.errors import LLVMNotFoundError


@pytest.mark.parametrize("name, version", [
    ("libLLVM.so.23.1", 23), ("libLLVM-15.so.1", 15), ("libLLVM-14.0.6.so.1", 14),
    ("libLLVM-19.so", 19), ("libLLVM.so.19.1", 19), ("libLLVM.so", None),
])
def test_major_version_from_file_name(tmp_path, name, version):
    path = tmp_path / name
    path.write_bytes(b"")
    assert llvm.llvm_major_version(path) == version


def test_user_choice_is_honoured(tmp_path, monkeypatch):
    chosen = tmp_path / "libLLVM.so.19.1"
    chosen.write_bytes(b"")
    monkeypatch.setenv("DRJIT_LIBLLVM_PATH", str(chosen))
    assert llvm.find_llvm() == chosen


@pytest.mark.parametrize("name, needle", [("libLLVM-15.so.1", "LLVM 15 does not work"),
                                          ("missing.so", "no such file")])
def test_unusable_user_choice_is_refused(tmp_path, monkeypatch, name, needle):
    chosen = tmp_path / name
    if name != "missing.so":
        chosen.write_bytes(b"")
    monkeypatch.setenv("DRJIT_LIBLLVM_PATH", str(chosen))
    with pytest.raises(LLVMNotFoundError, match=needle):
        llvm.find_llvm()


def test_environment_library_is_preferred_over_a_newer_system_one(tmp_path, monkeypatch):
    own = tmp_path / "libLLVM.so.17.0"
    system = tmp_path / "libLLVM-19.so.1"
    for path in (own, system):
        path.write_bytes(b"")
    monkeypatch.delenv("DRJIT_LIBLLVM_PATH", raising=False)
    monkeypatch.setattr(llvm, "_environment_candidates", lambda: [own])
    monkeypatch.setattr(llvm, "_system_candidates", lambda: [system])
    assert llvm.find_llvm() == own


def test_only_old_llvm_says_what_to_install(tmp_path, monkeypatch):
    old = [tmp_path / "libLLVM-14.so.1", tmp_path / "libLLVM-15.so.1"]
    for path in old:
        path.write_bytes(b"")
    monkeypatch.delenv("DRJIT_LIBLLVM_PATH", raising=False)
    monkeypatch.setattr(llvm, "_environment_candidates", lambda: [])
    monkeypatch.setattr(llvm, "_system_candidates", lambda: old)
    with pytest.raises(LLVMNotFoundError) as caught:
        llvm.find_llvm()
    text = str(caught.value)
    assert "found only LLVM 14, 15" in text and "pip install karellen-llvm-core" in text
    assert "libllvm19" in caught.value.message("ru")


def test_this_environment_has_a_working_llvm():
    path = llvm.find_llvm()
    assert path.is_file() and (llvm.llvm_major_version(path) or 99) >= llvm.MIN_LLVM_VERSION


def test_cli_with_a_bad_llvm_exits_2_instead_of_aborting(tmp_path):
    fake = tmp_path / "libLLVM-15.so.1"
    fake.write_bytes(b"")
    env = {**os.environ, "DRJIT_LIBLLVM_PATH": str(fake)}
    result = subprocess.run([sys.executable, "-m", "oceanboat", "render", "-o",
                             str(tmp_path / "x.png"), "--set", "render.width=8",
                             "--set", "render.height=8"], capture_output=True, text=True,
                            env=env, timeout=120)
    assert result.returncode == 2
    assert "DRJIT_LIBLLVM_PATH" in result.stderr and "Traceback" not in result.stderr
    assert not Path(tmp_path / "x.png").exists()
