"""`halfcar paper --out` and `halfcar equations --pdf --out` never replace what they did not write.

Every test runs in its own tmp_path, with the current folder and HOME inside
it, so that even a broken implementation can only touch tmp_path.  The CLI
refusals happen before `halfcar paper` computes anything, so they are cheap;
one full run (with --overwrite) is in test_paper.py.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path

import pytest

import halfcar.paper  # noqa: F401  (matplotlib caches its fonts under the real HOME, now)
from halfcar import staging
from halfcar.cli import main
from halfcar.staging import MARKER, OutputError, check_folder_target, staged_folder

PAPER = "halfcar paper"


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The current folder home/user/work in tmp_path, with a user's file; HOME is home/user."""
    home = tmp_path / "home" / "user"
    here = home / "work"
    here.mkdir(parents=True)
    (here / "thesis.tex").write_text("years of work")
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(here)
    return here


def snapshot(root: Path) -> dict[str, bytes | str]:
    """Every path under ``root`` (links as their target, folders as 'dir'), to compare."""
    found: dict[str, bytes | str] = {}
    for path in sorted(root.rglob("*")):
        key = str(path.relative_to(root))
        if path.is_symlink():
            found[key] = "-> " + os.readlink(path)
        elif path.is_dir():
            found[key] = "dir"
        else:
            found[key] = path.read_bytes()
    return found


def write_own(folder: Path, files: dict[str, str], writer: str = PAPER) -> None:
    """A folder as ``writer`` writes it (through staged_folder, cheaply)."""
    with staged_folder(folder, writer, overwrite=True) as staged:
        for name, text in files.items():
            (staged / name).write_text(text)


def refused(argv: list[str], capsys: pytest.CaptureFixture) -> str:
    """Run the CLI, expect a non-zero exit, return the one-line message."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    code = exc.value.code
    message = code if isinstance(code, str) else capsys.readouterr().err.strip()
    assert code not in (0, None)
    assert "\n" not in message.strip(), message
    return message


@pytest.mark.parametrize("out", [".", "./", "..", "../..", "../../.."])
def test_current_folder_and_its_ancestors_are_refused(
    work: Path, tmp_path: Path, out: str, capsys: pytest.CaptureFixture
) -> None:
    before = snapshot(tmp_path)
    message = refused(["paper", "--out", out, "--overwrite"], capsys)
    assert "current folder" in message and "choose another output folder" in message
    assert snapshot(tmp_path) == before


def test_the_current_folder_by_its_absolute_path_and_through_a_link_is_refused(
    work: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    (tmp_path / "link").symlink_to(work)
    before = snapshot(tmp_path)
    for out in (str(work), str(tmp_path / "link")):
        assert "is the current folder" in refused(["paper", "--out", out, "--overwrite"], capsys)
    assert snapshot(tmp_path) == before


def test_home_and_its_ancestors_are_refused(
    work: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # so that home is refused as home, not as an ancestor of here
    home = work.parent
    before = snapshot(tmp_path)
    assert "is the home folder" in refused(["paper", "--out", str(home), "--overwrite"], capsys)
    assert "ancestor of the home folder" in refused(
        ["paper", "--out", str(home.parent), "--overwrite"], capsys
    )
    assert snapshot(tmp_path) == before


def test_the_filesystem_root_is_refused() -> None:
    with pytest.raises(OutputError, match="is the filesystem root"):
        check_folder_target(Path("/"), PAPER, overwrite=True)


def test_a_folder_holding_files_halfcar_did_not_write_is_refused(
    work: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    results = work / "results"
    results.mkdir()
    (results / "data.csv").write_text("mine")
    (results / "notes.txt").write_text("mine too")
    before = snapshot(tmp_path)
    for flags in ([], ["--overwrite"]):
        message = refused(["paper", "--out", "results", *flags], capsys)
        assert "holds data.csv, which halfcar paper did not write" in message
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize(
    "change", ["extra file", "edited file", "link", "subfolder", "marker", "bad marker"]
)
def test_a_halfcar_folder_with_anything_of_someone_else_is_refused(
    work: Path, tmp_path: Path, change: str, capsys: pytest.CaptureFixture
) -> None:
    out = work / "halfcar-paper"
    write_own(out, {"fig3.csv": "a,b\n", "report.md": "# report\n"})
    expected = {
        "extra file": "holds my-notes.md, which halfcar paper did not write",
        "edited file": "holds report.md, changed since halfcar paper wrote it",
        "link": "holds report.md, which is not a file halfcar paper wrote",
        "subfolder": "holds sub, which halfcar paper did not write",
        "marker": "holds fig3.csv, which halfcar paper did not write",
        "bad marker": "holds fig3.csv, which halfcar paper did not write",
    }[change]
    if change == "extra file":
        (out / "my-notes.md").write_text("mine")
    elif change == "edited file":
        (out / "report.md").write_text("# report\nmy conclusions\n")
    elif change == "link":  # same name as a listed file, pointing at the user's file
        (out / "report.md").unlink()
        (out / "report.md").symlink_to(work / "thesis.tex")
    elif change == "subfolder":
        (out / "sub").mkdir()
        (out / "sub" / "x").write_text("mine")
    elif change == "marker":  # a marker written by another command does not make the files ours
        record = json.loads((out / MARKER).read_text())
        (out / MARKER).write_text(json.dumps({**record, "written_by": "someone"}))
    else:  # nor does one that is not a record at all
        (out / MARKER).write_text(json.dumps(["halfcar paper"]))
    before = snapshot(tmp_path)
    message = refused(["paper", "--out", str(out), "--overwrite"], capsys)
    assert expected in message and "not replaced" in message
    assert snapshot(tmp_path) == before


def test_the_marker_lists_every_file_with_its_sha256(tmp_path: Path) -> None:
    out = tmp_path / "out"
    write_own(out, {"a.csv": "1\n", "b.md": "two\n"})
    record = json.loads((out / MARKER).read_text())
    assert record["written_by"] == PAPER
    assert record["files"] == {
        "a.csv": hashlib.sha256(b"1\n").hexdigest(),
        "b.md": hashlib.sha256(b"two\n").hexdigest(),
    }
    assert sorted(p.name for p in out.iterdir()) == sorted([MARKER, "a.csv", "b.md"])


def test_overwrite_replaces_a_folder_halfcar_wrote_and_only_that(tmp_path: Path) -> None:
    (tmp_path / "neighbour.txt").write_text("keep")
    out = tmp_path / "out"
    write_own(out, {"old.csv": "old\n", "kept-name.md": "old\n"})
    with pytest.raises(OutputError, match="already exists; pass --overwrite"):
        write_own_without_overwrite(out)
    write_own(out, {"kept-name.md": "new\n"})
    assert sorted(p.name for p in out.iterdir()) == sorted([MARKER, "kept-name.md"])
    assert (out / "kept-name.md").read_text() == "new\n"
    # No staging or retired folder is left beside it, and the neighbour is untouched.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["neighbour.txt", "out"]


def write_own_without_overwrite(folder: Path) -> None:
    with staged_folder(folder, PAPER) as staged:
        (staged / "x").write_text("x")


def test_an_empty_folder_may_be_replaced(tmp_path: Path) -> None:
    out = tmp_path / "empty"
    out.mkdir()
    write_own(out, {"a": "1"})
    assert (out / "a").read_text() == "1"


def test_a_link_to_a_halfcar_folder_is_followed_and_stays_a_link(tmp_path: Path) -> None:
    real = tmp_path / "disk" / "results"
    real.parent.mkdir()
    write_own(real, {"a": "old"})
    link = tmp_path / "results"
    link.symlink_to(real)
    write_own(link, {"a": "new"})
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert (real / "a").read_text() == "new"
    assert sorted(p.name for p in real.parent.iterdir()) == ["results"]


def test_a_link_to_someone_elses_folder_or_to_nothing_is_refused(
    work: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "data.csv").write_text("theirs")
    (tmp_path / "to-theirs").symlink_to(theirs)
    (tmp_path / "dangling").symlink_to(tmp_path / "missing")
    before = snapshot(tmp_path)
    message = refused(["paper", "--out", str(tmp_path / "to-theirs"), "--overwrite"], capsys)
    assert f"(a link to {theirs}) holds data.csv" in message
    message = refused(["paper", "--out", str(tmp_path / "dangling"), "--overwrite"], capsys)
    assert "symbolic link to" in message and "does not exist" in message
    assert snapshot(tmp_path) == before


def test_a_file_is_not_replaced_by_a_folder(work: Path, capsys: pytest.CaptureFixture) -> None:
    message = refused(["paper", "--out", "thesis.tex", "--overwrite"], capsys)
    assert "exists and is not a folder" in message
    assert (work / "thesis.tex").read_text() == "years of work"


def test_a_missing_parent_is_refused_for_paper_and_equations_alike(
    work: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    before = snapshot(tmp_path)
    for argv in (
        ["paper", "--out", "no/such/folder"],
        ["equations", "quarter_car_1dof", "--pdf", "--out", "no/such/car.pdf"],
    ):
        message = refused(argv, capsys)
        assert f"the folder {work / 'no' / 'such'} does not exist (create it first)" in message
    assert snapshot(tmp_path) == before


def test_a_failure_midway_leaves_the_old_folder_as_it_was(tmp_path: Path) -> None:
    out = tmp_path / "out"
    write_own(out, {"a": "old"})
    before = snapshot(tmp_path)
    with pytest.raises(RuntimeError, match="disk full"):
        with staged_folder(out, PAPER, overwrite=True) as staged:
            (staged / "a").write_text("new")
            raise RuntimeError("disk full")
    assert snapshot(tmp_path) == before


def test_a_file_added_while_running_stops_the_replacement(tmp_path: Path) -> None:
    out = tmp_path / "out"
    write_own(out, {"a": "old"})
    with pytest.raises(OutputError, match="holds late.txt, which halfcar paper did not write"):
        with staged_folder(out, PAPER, overwrite=True) as staged:
            (staged / "a").write_text("new")
            (out / "late.txt").write_text("mine")  # after the first check
    assert (out / "a").read_text() == "old" and (out / "late.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_the_retired_folder_loses_only_what_halfcar_wrote(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Even if a file slips in after the last check, deleting the old folder spares it."""
    out = tmp_path / "out"
    write_own(out, {"a": "old"})
    with pytest.raises(OutputError, match="late.txt appeared") as exc:
        with staged_folder(out, PAPER, overwrite=True) as staged:
            (staged / "a").write_text("new")
            monkeypatch.setattr(staging, "_check_replaceable", lambda *args: None)
            (out / "late.txt").write_text("mine")
    assert (out / "a").read_text() == "new"
    kept = list(tmp_path.rglob("late.txt"))
    assert len(kept) == 1 and kept[0].read_text() == "mine"
    assert f"kept in {kept[0].parent}" in str(exc.value)


@pytest.mark.parametrize(
    "name", ["../victim.txt", "{victim}", "sub/../../victim.txt", "..", ".", ""]
)
def test_a_record_naming_paths_outside_its_folder_deletes_nothing(
    tmp_path: Path, name: str
) -> None:
    """A record is never trusted to say what may be deleted: only entries of the folder."""
    victim = tmp_path / "victim.txt"
    victim.write_text("a user's file")
    out = tmp_path / "out"
    write_own(out, {"a.csv": "1\n"})
    record = json.loads((out / MARKER).read_text())
    record["files"][name.format(victim=victim)] = hashlib.sha256(b"a user's file").hexdigest()
    (out / MARKER).write_text(json.dumps(record))
    before = snapshot(tmp_path)
    with pytest.raises(OutputError, match="did not write"):
        write_own(out, {"a.csv": "2\n"})
    assert snapshot(tmp_path) == before
    # Even past the checks, retiring the folder deletes only what is in it.
    staging._remove_retired(out, PAPER)
    assert victim.read_text() == "a user's file"


# --- halfcar equations --pdf --out FILE ------------------------------------------------


def _need_latex() -> None:
    if shutil.which("latexmk") is None and shutil.which("pdflatex") is None:
        if os.environ.get("CI"):
            pytest.fail("CI must have pdflatex (.ci/run installs it)")
        pytest.skip("no LaTeX engine here")


@pytest.mark.parametrize(
    "existing",
    [b"my notes\n", b"%PDF-1.4\n% someone else's paper\n%%EOF\n"],
    ids=["text", "foreign pdf"],
)
@pytest.mark.parametrize("out", ["car.pdf", None], ids=["--out", "default name"])
def test_equations_never_replaces_a_file_it_did_not_write(
    work: Path, tmp_path: Path, existing: bytes, out: str | None, capsys: pytest.CaptureFixture
) -> None:
    target = work / (out or "quarter_car_1dof.pdf")
    target.write_bytes(existing)
    before = snapshot(tmp_path)
    where = ["--out", out] if out else []
    for flags in ([], ["--overwrite"]):
        message = refused(["equations", "quarter_car_1dof", "--pdf", *where, *flags], capsys)
        assert "halfcar equations did not write it, so it is not replaced" in message
    assert snapshot(tmp_path) == before


def test_equations_refuses_a_folder_as_its_file(work: Path, capsys: pytest.CaptureFixture) -> None:
    (work / "out").mkdir()
    assert "is a folder" in refused(
        ["equations", "quarter_car_1dof", "--pdf", "--out", "out"], capsys
    )
    assert "is a folder" in refused(
        ["equations", "quarter_car_1dof", "--pdf", "--out", "."], capsys
    )
    assert sorted(p.name for p in work.iterdir()) == ["out", "thesis.tex"]


def test_equations_replaces_its_own_pdf_only_with_overwrite(
    work: Path, capsys: pytest.CaptureFixture
) -> None:
    _need_latex()
    assert main(["equations", "quarter_car_1dof", "--pdf", "--out", "car.pdf"]) == 0
    first = (work / "car.pdf").read_bytes()
    assert first.startswith(b"%PDF-")
    message = refused(["equations", "quarter_car_1dof", "--pdf", "--out", "car.pdf"], capsys)
    assert "already exists; pass --overwrite" in message
    assert (work / "car.pdf").read_bytes() == first
    (work / "link.pdf").symlink_to(work / "car.pdf")
    args = ["equations", "half_car_2dof", "--pdf", "--out", "link.pdf", "--overwrite"]
    assert main(args) == 0
    assert (work / "link.pdf").is_symlink()  # written through the link
    second = (work / "car.pdf").read_bytes()
    assert second.startswith(b"%PDF-") and second != first
    # Nothing else was left beside it (no staged temporary file).
    assert sorted(p.name for p in work.iterdir()) == ["car.pdf", "link.pdf", "thesis.tex"]
    # Once a user changed it (an annotation saved incrementally), it is theirs.
    annotated = second + b"\n% a reader's annotation\n%%EOF\n"
    (work / "car.pdf").write_bytes(annotated)
    message = refused(
        ["equations", "half_car_2dof", "--pdf", "--out", "car.pdf", "--overwrite"], capsys
    )
    assert "did not write it, so it is not replaced" in message
    assert (work / "car.pdf").read_bytes() == annotated


def test_the_pdf_seal_detects_any_change(tmp_path: Path) -> None:
    from halfcar import equations_pdf

    mark = b"/HalfcarWriter (halfcar equations sha256:" + b"0" * 64 + b")"
    sealed = equations_pdf._seal(b"%PDF-1.5\n1 0 obj << " + mark + b" >> endobj\n%%EOF\n")
    path = tmp_path / "a.pdf"
    path.write_bytes(sealed)
    assert equations_pdf.is_sealed(path)
    for i in (0, 12, len(sealed) // 2, len(sealed) - 2):
        changed = bytearray(sealed)
        changed[i] ^= 0x01
        path.write_bytes(bytes(changed))
        assert not equations_pdf.is_sealed(path), i
    path.write_bytes(sealed.replace(b"%%EOF", b"%%EOF\n%%EOF"))
    assert not equations_pdf.is_sealed(path)


@pytest.mark.parametrize("out", ["", "newdir/", "sub/dir/"])
def test_equations_out_must_name_a_file(
    work: Path, tmp_path: Path, out: str, capsys: pytest.CaptureFixture
) -> None:
    before = snapshot(tmp_path)
    message = refused(["equations", "quarter_car_1dof", "--pdf", "--out", out], capsys)
    assert "is not a file name" in message
    assert snapshot(tmp_path) == before


def test_a_huge_file_is_refused_without_reading_it(tmp_path: Path) -> None:
    from halfcar import equations_pdf

    big = tmp_path / "big.pdf"
    with big.open("wb") as handle:  # sparse: no disk, and never read whole
        handle.write(b"%PDF-1.5\n")
        handle.truncate(equations_pdf.MAX_BYTES + 1)
    assert not equations_pdf.is_sealed(big)


def test_a_signal_while_the_staging_folder_is_made_leaves_nothing(tmp_path, monkeypatch) -> None:
    # The window the staging folder could outlive a SIGTERM in: made, but its
    # name not yet known to the cleanup.  The signal is held until it is.
    import os
    import signal
    import tempfile
    import threading

    made = []
    real = tempfile.mkdtemp

    def mkdtemp_then_signal(*args, **kwargs):
        path = real(*args, **kwargs)
        made.append(path)
        # From another thread, as where the kernels' thread pool runs: Python
        # still handles it in the main thread.
        sender = threading.Thread(target=os.kill, args=(os.getpid(), signal.SIGTERM))
        sender.start()
        sender.join()
        return path

    def stop(signum, frame):
        raise SystemExit(128 + signum)

    monkeypatch.setattr(tempfile, "mkdtemp", mkdtemp_then_signal)
    previous = signal.signal(signal.SIGTERM, stop)
    try:
        with pytest.raises(SystemExit) as stopped, staged_folder(tmp_path / "out", "test"):
            pytest.fail("the body ran after the signal")
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert stopped.value.code == 143
    assert made and list(tmp_path.iterdir()) == []
