"""The documentation stays true: the parameter reference is what the declarations say, the
README stays a front door, and every file a document or a source file points to exists here."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from terp_training import core
from terp_training.docs import param_docs
from terp_training.paths import SOURCE_ROOT

README = SOURCE_ROOT / "README.md"


def tracked(*patterns: str) -> list[str]:
    out = subprocess.run(
        ["git", "-C", str(SOURCE_ROOT), "ls-files", *patterns],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    return [p for p in out if (SOURCE_ROOT / p).is_file()]


def test_parameter_reference_is_generated_from_the_declarations():
    assert param_docs.PATH.read_text(encoding="utf-8") == param_docs.render(), (
        "docs/parameters.md is out of date: run make docs"
    )


def test_parameter_reference_lists_every_compiled_default():
    # The reference reads config/param_fields.json; this ties it to the compiled cores too.
    text = param_docs.PATH.read_text(encoding="utf-8")
    for defaults in (core.default_params(), core.default_planner_params()):
        for name, value in defaults.items():
            shown = param_docs._value(value)
            assert re.search(rf"^\| {name} \| {re.escape(shown)} \|", text, re.M), name


def test_parameter_reference_renders_ranges_and_values():
    assert param_docs._range(0.5, 0.02, 10.0) == "0.02..10"
    assert param_docs._range(0.0, 0.0, float("inf")) == ">= 0"
    assert param_docs._range(0.0, 0.0, None) == ">= 0"
    assert param_docs._range("filled", 0.0, 0.0) == ""
    assert param_docs._range(True, None, None) == ""
    assert param_docs._value(True) == "true"
    assert param_docs._value("") == '""'
    assert param_docs._value(1e-6) == "1e-06"
    assert param_docs._value((16, 900)) == "16, 900"


def test_readme_is_a_front_door():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 250, f"README.md has {len(lines)} lines; depth belongs in docs/"
    text = "\n".join(lines)
    assert "make demo" in text and "make test" in text


MARKDOWN_LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


@pytest.mark.parametrize("doc", tracked("*.md"))
def test_markdown_links_point_into_the_repository(doc):
    path = SOURCE_ROOT / doc
    for target in MARKDOWN_LINK.findall(path.read_text(encoding="utf-8")):
        if re.match(r"[a-z]+://", target):
            continue
        assert (path.parent / target).exists(), f"{doc} links to {target}, which is not here"


OUTSIDE = re.compile(r"REFERENCE\.md|STYLE\.md|STYLE rule|\.\./shared")


def test_nothing_cites_a_file_outside_the_repository():
    hits = []
    for name in tracked():
        path = SOURCE_ROOT / name
        if path.suffix in {".png", ".pt", ".jsonl"} or path == Path(__file__):
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        lines = enumerate(text.splitlines(), 1)
        hits += [f"{name}:{i}" for i, line in lines if OUTSIDE.search(line)]
    assert not hits, f"cited files that are not in this repository: {hits}"
