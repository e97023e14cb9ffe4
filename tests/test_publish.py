"""License, citation and the publishing workflow.

The citation file and the workflow are validated offline against the schemas that
check-jsonschema ships (the Citation File Format's and GitHub's workflow schema; its command,
run in this process); each check is shown to fail on a broken copy.  The PDF of the book is
checked in ``test_browser.py``, built on the same build of the stored outputs as the HTML.
"""
import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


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
