"""``oceanboat new``: a commented starter scene that loads back as the default scene (issue 15)."""

from __future__ import annotations

import re

from oceanboat.cli import main
from oceanboat.scene.model import default_scene, describe_parameters, load_scene
from oceanboat.scene.starter import starter_text


def test_the_starter_loads_back_as_the_default_scene(tmp_path):
    path = tmp_path / "mine.toml"
    assert main(["new", str(path)]) == 0
    assert path.read_text() == starter_text()
    assert load_scene(path).to_dict() == default_scene().to_dict()


def test_every_parameter_is_in_the_starter_with_its_comment():
    text = starter_text()
    tables = {}
    table = ""
    for line in text.splitlines():
        if line.startswith("["):
            table = line.strip("[]")
        match = re.match(r"^(?:# )?(\w+) = ", line)
        if match:
            tables.setdefault(table, set()).add(match.group(1))
    for row in describe_parameters():
        group, _, key = row["name"].rpartition(".")
        assert key in tables.get(group, set()), row["name"]
        assert row["doc"] in text, row["name"]


def test_an_existing_file_is_never_replaced(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    path.write_text("# my scene\n")
    assert main(["new", str(path)]) == 2
    assert path.read_text() == "# my scene\n"
    assert "FILE.toml" in capsys.readouterr().err
    assert main(["new", str(tmp_path / "mine.txt")]) == 2
    assert not (tmp_path / "mine.txt").exists()
