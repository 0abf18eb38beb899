"""Every Python block of the README and the user guide (docs/) runs: each is executed on its own,
from the repository root (where its paths, such as model.yaml, are relative to), and must not
raise. So the documented Python cannot drift from the package."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def blocks(text, lang):
    """The fenced blocks of `text` whose info string is `lang`, as (first line, code)."""
    out, start, body, inside = [], None, [], False
    for i, line in enumerate(text.splitlines(), 1):
        fence = line.lstrip().startswith("```")
        if fence and not inside:
            inside, start, body = True, (i + 1 if line.strip()[3:].strip() == lang else None), []
        elif fence:
            inside = False
            if start is not None:
                out.append((start, "\n".join(body) + "\n"))
        elif inside:
            body.append(line)
    return out


def documents():
    """The README and the guide's pages."""
    return [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))


CASES = [
    pytest.param(code, id=f"{doc.relative_to(ROOT)}:{line}")
    for doc in documents()
    for line, code in blocks(doc.read_text(encoding="utf-8"), "python")
]


def test_blocks_are_found():
    # The README and docs/python.md have one each: a parser that found none would pass vacuously.
    assert len(CASES) >= 2
    assert blocks("```python\nx = 1\n```\n```sh\nls\n```\n", "python") == [(2, "x = 1\n")]


@pytest.mark.parametrize("code", CASES)
def test_block_runs(code, monkeypatch):
    monkeypatch.chdir(ROOT)
    exec(compile(code, "<doc block>", "exec"), {"__name__": "__doc_block__"})


def test_a_failing_block_fails(monkeypatch):
    # Negative control: a block that uses the package wrongly raises, so test_block_runs can fail.
    monkeypatch.chdir(ROOT)
    with pytest.raises(Exception):
        exec('import vdcgen\nvdcgen.Model("no/such/model.yaml")\n', {})
    assert os.getcwd() == str(ROOT)
