"""License, citation, the PDF of the book and the publishing workflow.

The citation file and the workflow are validated offline against the schemas that
check-jsonschema ships (the Citation File Format's and GitHub's workflow schema; its command,
run in this process); each check is shown to fail on a broken copy.  The PDF is built from the stored outputs with the README's
builder and checked by text extraction (pdftotext) and image listing (pdfimages).
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _validate(schema, path):
    """check-jsonschema's command (in requirements.txt) on ``path``, run in this process through
    click's test runner: the same command as ``check-jsonschema --builtin-schema SCHEMA PATH``,
    without starting an interpreter (and importing jsonschema) for each of the four checks."""
    from types import SimpleNamespace

    import check_jsonschema
    from click.testing import CliRunner
    r = CliRunner().invoke(check_jsonschema.main, ["--builtin-schema", schema, str(path)])
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        raise r.exception
    return SimpleNamespace(returncode=r.exit_code, stdout=r.output, stderr="")


def _readme_block(heading):
    """The first ```bash block after a README heading."""
    part = README.split(heading, 1)[1]
    return re.search(r"```bash\n(.*?)```", part, re.S).group(1).strip()


def test_license_and_its_statements():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License") and "Neither the name of the copyright holder" in text
    assert "CC-BY-4.0" in text and "not redistributed" in text
    assert "BSD-3-Clause" in README and "CC-BY-4.0" in README
    footer = yaml.safe_load((ROOT / "_config.yml").read_text())["html"]["extra_footer"]
    assert "BSD-3-Clause" in footer and "CC-BY-4.0" in footer and "no figure" in footer


def test_citation_file_validates_and_cites_the_paper(tmp_path):
    cff = ROOT / "CITATION.cff"
    r = _validate("vendor.citation-file-format", cff)
    assert r.returncode == 0, r.stdout + r.stderr
    data = yaml.safe_load(cff.read_text())
    assert data["license"] == "BSD-3-Clause"
    paper = data["references"][0]
    bib = (ROOT / "references.bib").read_text()
    entry = bib.split("@article{paper2019,", 1)[1].split("\n}", 1)[0]
    assert paper["title"] in entry and paper["journal"] in entry and str(paper["year"]) in entry
    assert [a["family-names"] for a in paper["authors"]] == re.findall(r"(\w+), [A-Z]\.", entry)
    # the validator can fail: a copy without authors and with a bad date does not validate
    bad = dict(data)
    bad.pop("authors")
    bad["date-released"] = "yesterday"
    (tmp_path / "CITATION.cff").write_text(yaml.safe_dump(bad))
    assert _validate("vendor.citation-file-format", tmp_path / "CITATION.cff").returncode != 0
    intro = (ROOT / "book" / "intro.ipynb").read_text()
    assert "CITATION.cff" in intro and "Meccanica" in intro


def test_workflow_validates_and_runs_the_readme_build_command(tmp_path):
    wf = ROOT / ".github" / "workflows" / "book.yml"
    r = _validate("vendor.github-workflows", wf)
    assert r.returncode == 0, r.stdout + r.stderr
    data = yaml.safe_load(wf.read_text())
    runs = [s["run"].strip() for job in data["jobs"].values() for s in job["steps"] if "run" in s]
    assert runs == [_readme_block("## Build the book")]
    uses = [s.get("uses", "") for job in data["jobs"].values() for s in job["steps"]]
    assert any(u.startswith("actions/deploy-pages") for u in uses)
    assert any(u.startswith("actions/upload-pages-artifact") for u in uses)
    bad = wf.read_text().replace("runs-on: ubuntu-latest", "runs_on: ubuntu-latest", 1)
    (tmp_path / "book.yml").write_text(bad)
    assert _validate("vendor.github-workflows", tmp_path / "book.yml").returncode != 0
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    assert cfg["repository"]["url"].startswith("https://github.com/")
    assert not cfg["html"]["use_repository_button"] and not cfg["launch_buttons"]["binderhub_url"]
    assert cfg["repository"]["url"] in README          # the README says what to set


def _tools():
    return all(shutil.which(t) for t in ("xelatex", "latexmk", "pdftotext", "pdfinfo", "pdfimages"))


@pytest.fixture(scope="module")
def pdf(tmp_path_factory):
    if not _tools():
        if IN_CI:
            pytest.fail("xelatex, latexmk and poppler-utils are missing: .ci/run installs them")
        pytest.skip("the PDF needs Debian's TeX packages (README: Print the book)")
    cmd = _readme_block("## Print the book").splitlines()[-1]
    assert cmd.endswith("jupyter-book build . --builder pdflatex"), cmd
    out = tmp_path_factory.mktemp("pdf")
    # the README's builder, from the stored outputs (no re-execution: the build test does that)
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    cfg["execute"]["execute_notebooks"] = "off"
    ext = cfg["sphinx"]["local_extensions"]              # found from the temporary config's folder
    cfg["sphinx"]["local_extensions"] = {k: str(ROOT / v) for k, v in ext.items()}
    conf = out / "_config.yml"
    conf.write_text(yaml.safe_dump(cfg))
    jb = shutil.which("jupyter-book") or os.path.join(os.path.dirname(sys.executable), "jupyter-book")
    r = subprocess.run([jb, "build", str(ROOT), "--builder", "pdflatex",
                        "--config", str(conf), "--path-output", str(out)],
                       capture_output=True, text=True, cwd=ROOT, timeout=900)
    path = out / "_build" / "latex" / "fracpipe.pdf"
    assert r.returncode == 0 and path.exists(), (r.stdout[-3000:] + r.stderr[-3000:])
    # book/_ext/xdvpdf.py: the passes write .xdv and one xdvipdfmx makes the PDF
    assert "Running 'xdvipdfmx" in r.stdout + r.stderr, r.stdout[-3000:]
    return path


def test_pdf_has_every_chapter_the_figures_equation_numbers_and_bibliography(pdf):
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True).stdout
    pages = int(re.search(r"Pages:\s+(\d+)", info).group(1))
    assert pages > 100
    text = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True, text=True).stdout
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    import json
    for part in toc["parts"]:
        for ch in part["chapters"]:
            f = ROOT / (ch["file"] + (".ipynb" if (ROOT / (ch["file"] + ".ipynb")).exists() else ".md"))
            title = (next(c for c in json.loads(f.read_text())["cells"] if c["cell_type"] == "markdown")["source"][0]
                     if f.suffix == ".ipynb" else f.read_text().splitlines()[0])
            title = title.lstrip("# ").strip().split("(")[0].split(":")[0].strip()
            flat = " ".join(text.replace("\u2019", "'").split()).casefold()
            assert " ".join(title.split()[:3]).casefold() in flat, title
    # the paper's equation numbers (tagged as in the HTML book) and the book's own
    for tag in ("(46)", "(29)", "(P1)", "(S1)", "(H1)"):
        assert tag in text, tag
    assert "Javadi" in text and "Nayfeh" in text                   # the bibliography
    images = subprocess.run(["pdfimages", "-list", str(pdf)], capture_output=True, text=True).stdout
    n_images = len([ln for ln in images.splitlines()[2:] if ln.strip()])
    assert n_images >= 25 + 10                                       # the 25 paper figures and the book's
    for n in (2, 8, 26):
        assert re.search(rf"Fig\.\s*{n}\b", text), n
