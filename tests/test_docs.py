"""The project's own documents: every docs/ file and docs/PHYSICS.md section the code and docs cite exists."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [p for pattern in ("sphbench/**/*.py", "catalogue/**/*.toml", "benchmarks/*.py", "docs/*.md", "docs/*.in",
                             "README.md", "benchmarks/README.md")
           for p in ROOT.glob(pattern)]


def test_cited_physics_sections_exist():
    headings = set(re.findall(r"^## (\d+)\.", (ROOT / "docs" / "PHYSICS.md").read_text(), re.M))
    cited = {}
    for p in SOURCES:
        for n in re.findall(r"docs/PHYSICS\.md`?,? (?:section )?(\d+)", p.read_text()):
            cited.setdefault(n, []).append(p.relative_to(ROOT).as_posix())
    assert cited, "no file cites a section of docs/PHYSICS.md"
    missing = {n: files for n, files in cited.items() if n not in headings}
    assert not missing, f"docs/PHYSICS.md has no section {missing}"


def test_cited_docs_exist_and_physics_is_cited_in_docs():
    for p in SOURCES:
        text = p.read_text()
        for name in re.findall(r"docs/([A-Za-z0-9_]+\.md)", text):
            assert (ROOT / "docs" / name).exists(), f"{p.relative_to(ROOT)} cites docs/{name}, which does not exist"
        # PHYSICS.md lives in docs/: a bare citation points nowhere
        assert not re.search(r"(?<!docs/)\bPHYSICS\.md", text), f"{p.relative_to(ROOT)} cites PHYSICS.md outside docs/"
