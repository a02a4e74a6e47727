"""Offline tests of lure.fetch: a local HTTP server stands in for GitHub."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import threading
import urllib.parse
from collections.abc import Callable, Iterator
from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

import lure
from lure.fetch import (
    DATASETS,
    MANIFEST_DIR,
    ChecksumError,
    FetchError,
    data_home,
    dataset_path,
    fetch,
    sha256_file,
)

REPO = Path(lure.__file__).resolve().parents[1]
SHARED = REPO.parent / "shared" / "data" / "papaspyros2019"
NAME = "papaspyros2019"
TRIAL = "fish_only/2_fish_only/trajectories_nogaps.txt"
ROBOT = "Despotic_model/1_Despotic_model/robot_index.txt"
SUBSET = ["Readme.md", TRIAL, ROBOT, "Follower_model/1_Follower_model/robot_index.txt"]

needs_data = pytest.mark.skipif(not SHARED.is_dir(), reason=f"{SHARED} not present")


class Handler(SimpleHTTPRequestHandler):
    """Serves files whole, optionally honours Range, and can cut a response short."""

    server: Server

    def log_message(self, format: str, *args: object) -> None:  # noqa: A002
        pass

    def do_GET(self) -> None:
        srv = self.server
        rel = urllib.parse.unquote(self.path.lstrip("/"))
        rng = self.headers.get("Range")
        path = Path(self.translate_path(self.path))
        if not path.is_file():
            srv.requests.append((rel, rng, 404))
            self.send_error(404)
            return
        data = path.read_bytes()
        start = 0
        if srv.range_ok and rng and rng.startswith("bytes="):
            start = int(rng[6:].split("-")[0])
            status = 206
        else:
            status = 200
        srv.requests.append((rel, rng, status))
        body = data[start:]
        self.send_response(status)
        if status == 206:
            self.send_header("Content-Range", f"bytes {start}-{len(data) - 1}/{len(data)}")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        cut = srv.drop_once.pop(rel, None)
        if cut is None and rel in srv.drop_always:
            cut = srv.drop_always[rel]
        if cut is not None:  # simulate a dropped connection
            self.wfile.write(body[:cut])
            self.wfile.flush()
            self.close_connection = True
            return
        self.wfile.write(body)


class Server(ThreadingHTTPServer):
    """Records (path, Range header, status) of every request."""

    def __init__(self, root: Path, range_ok: bool):
        super().__init__(("127.0.0.1", 0), partial(Handler, directory=str(root)))
        self.requests: list[tuple[str, str | None, int]] = []
        self.range_ok = range_ok
        self.drop_once: dict[str, int] = {}
        self.drop_always: dict[str, int] = {}

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.server_address[1]}/"


@pytest.fixture
def serve() -> Iterator[Callable[..., Server]]:
    """Factory starting a threaded HTTP server on a folder; all are stopped at teardown."""
    servers: list[Server] = []

    def start(root: Path = SHARED, range_ok: bool = False) -> Server:
        srv = Server(root, range_ok)
        threading.Thread(target=srv.serve_forever, args=(0.05,), daemon=True).start()
        servers.append(srv)
        return srv

    yield start
    for srv in servers:
        srv.shutdown()
        srv.server_close()


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fresh cache root in tmp_path, set as $LURE_DATA."""
    root = tmp_path / "cache"
    monkeypatch.setenv("LURE_DATA", str(root))
    monkeypatch.setenv("LURE_PAPASPYROS_URL", "http://127.0.0.1:9/")  # never the internet
    return root


def manifest() -> dict:
    return json.loads((MANIFEST_DIR / "papaspyros2019.json").read_text())


def expected(rel: str) -> str:
    return next(f["sha256"] for f in manifest()["files"] if f["path"] == rel)


def test_manifest_metadata() -> None:
    m = manifest()
    assert MANIFEST_DIR == REPO / "data" / "manifests"
    assert m["repository"] == "https://github.com/epfl-mobots/plos_one_experiments"
    assert m["base_url"] == (
        f"https://raw.githubusercontent.com/epfl-mobots/plos_one_experiments/{m['branch']}/")
    assert m["doi_badge"] == "https://zenodo.org/badge/latestdoi/180315988"
    assert "e0220559" in m["citation"]
    assert m["total_size"] == sum(f["size"] for f in m["files"])
    assert DATASETS[NAME].files()[0].path == m["files"][0]["path"]


@needs_data
def test_manifest_matches_shared_copy() -> None:
    on_disk = {p.relative_to(SHARED).as_posix(): p for p in SHARED.rglob("*") if p.is_file()}
    files = {f["path"]: f for f in manifest()["files"]}
    assert set(files) == set(on_disk)
    for rel, f in files.items():
        assert on_disk[rel].stat().st_size == f["size"], rel
        assert sha256_file(on_disk[rel]) == f["sha256"], rel


def test_data_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("LURE_DATA", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert data_home() == tmp_path / ".cache" / "lure"
    monkeypatch.setenv("LURE_DATA", str(tmp_path / "elsewhere"))
    assert data_home() == tmp_path / "elsewhere"


def test_bad_names(cache: Path) -> None:
    with pytest.raises(FetchError, match="unknown data set"):
        fetch("nope", progress=False)
    with pytest.raises(FetchError, match="matches no file"):
        fetch(NAME, base_url="http://127.0.0.1:9/", files=["no/such/file"], progress=False)


@needs_data
def test_fetch_subset_into_default_cache(cache: Path, serve: Callable[..., Server]) -> None:
    srv = serve()
    folder = fetch(NAME, base_url=srv.url, files=SUBSET, progress=False)
    assert folder == cache / NAME
    for rel in SUBSET:
        assert sha256_file(folder / rel) == expected(rel)
    assert not list(folder.rglob("*.part"))
    assert sorted(r for r, _, _ in srv.requests) == sorted(SUBSET)
    assert dataset_path(NAME) is None  # a subset is not a complete copy


@needs_data
def test_second_run_downloads_nothing_force_downloads_again(
        cache: Path, serve: Callable[..., Server]) -> None:
    srv = serve()
    fetch(NAME, base_url=srv.url, files=SUBSET, progress=False)
    n = len(srv.requests)
    fetch(NAME, base_url=srv.url, files=SUBSET, progress=False)
    assert len(srv.requests) == n
    fetch(NAME, base_url=srv.url, files=SUBSET, progress=False, force=True)
    assert len(srv.requests) == 2 * n


@needs_data
def test_env_base_url_and_dest(tmp_path: Path, cache: Path, serve: Callable[..., Server],
                               monkeypatch: pytest.MonkeyPatch) -> None:
    srv = serve()
    monkeypatch.setenv("LURE_PAPASPYROS_URL", srv.url.rstrip("/"))
    folder = fetch(NAME, dest=tmp_path / "other", files=["Readme.md"], progress=False)
    assert folder == tmp_path / "other" / NAME
    assert (folder / "Readme.md").read_bytes() == (SHARED / "Readme.md").read_bytes()
    assert not cache.exists()


@needs_data
def test_dropped_connection_is_retried(cache: Path, serve: Callable[..., Server],
                                       capsys: pytest.CaptureFixture[str]) -> None:
    srv = serve()
    srv.drop_once[TRIAL] = 100_000
    folder = fetch(NAME, base_url=srv.url, files=[TRIAL], backoff=0)  # with a progress bar
    assert sha256_file(folder / TRIAL) == expected(TRIAL)
    assert [s for r, _, s in srv.requests if r == TRIAL] == [200, 200]  # no Range: restart
    err = capsys.readouterr().err
    assert "retry 1/2" in err and "100%" in err and NAME in err


@needs_data
def test_interrupted_run_resumes_with_range(cache: Path, serve: Callable[..., Server]) -> None:
    srv = serve(range_ok=True)
    srv.drop_always[TRIAL] = 500_000
    with pytest.raises(FetchError, match=rf"{TRIAL}: download failed after 3 tries"):
        fetch(NAME, base_url=srv.url, files=[TRIAL], progress=False, backoff=0)
    part = cache / NAME / (TRIAL + ".part")
    assert part.stat().st_size == 3 * 500_000  # each try appended to the part file
    assert not (cache / NAME / TRIAL).exists()
    assert [rng for r, rng, _ in srv.requests] == [None, "bytes=500000-", "bytes=1000000-"]
    srv.drop_always.clear()
    folder = fetch(NAME, base_url=srv.url, files=[TRIAL], progress=False)
    assert sha256_file(folder / TRIAL) == expected(TRIAL)
    assert srv.requests[-1] == (TRIAL, "bytes=1500000-", 206)
    assert not part.exists()


@needs_data
def test_truncated_part_restarts_without_range(cache: Path,
                                                serve: Callable[..., Server]) -> None:
    srv = serve(range_ok=False)
    target = cache / NAME / TRIAL
    target.parent.mkdir(parents=True)
    (target.parent / (target.name + ".part")).write_bytes((SHARED / TRIAL).read_bytes()[:12345])
    fetch(NAME, base_url=srv.url, files=[TRIAL], progress=False)
    assert sha256_file(target) == expected(TRIAL)
    assert srv.requests == [(TRIAL, "bytes=12345-", 200)]


@needs_data
def test_corrupt_local_file_is_replaced(cache: Path, serve: Callable[..., Server]) -> None:
    srv = serve()
    target = cache / NAME / ROBOT
    target.parent.mkdir(parents=True)
    target.write_bytes(b"9\n")
    fetch(NAME, base_url=srv.url, files=[ROBOT], progress=False)
    assert target.read_bytes() == (SHARED / ROBOT).read_bytes()


@needs_data
@pytest.mark.parametrize("content", [b"5\n", b"0\n\n\n", b""], ids=["same-size", "4B", "0B"])
def test_corrupt_served_file_raises_checksum_error(
        tmp_path: Path, cache: Path, serve: Callable[..., Server], content: bytes) -> None:
    (tmp_path / "srv" / ROBOT).parent.mkdir(parents=True)
    (tmp_path / "srv" / ROBOT).write_bytes(content)
    srv = serve(tmp_path / "srv")
    with pytest.raises(ChecksumError) as info:
        fetch(NAME, base_url=srv.url, files=[ROBOT], progress=False)
    want = (f"{ROBOT}: checksum mismatch: expected {expected(ROBOT)}, "
            f"got {hashlib.sha256(content).hexdigest()}" if len(content) == 2
            else f"{ROBOT}: checksum mismatch: expected 2 bytes, got {len(content)} bytes")
    assert str(info.value).startswith(want)
    assert not (cache / NAME / ROBOT).exists()
    assert not (cache / NAME / (ROBOT + ".part")).exists()


@needs_data
def test_missing_file_is_a_clear_error(tmp_path: Path, cache: Path,
                                       serve: Callable[..., Server]) -> None:
    srv = serve(tmp_path)
    with pytest.raises(FetchError, match="Readme.md: HTTP 404"):
        fetch(NAME, base_url=srv.url, files=["Readme.md"], progress=False)


@needs_data
def test_cli(tmp_path: Path, serve: Callable[..., Server]) -> None:
    srv = serve()
    script = REPO / "scripts" / "fetch_data.py"
    run = [sys.executable, str(script), NAME, "--dest", str(tmp_path), "--base-url", srv.url]
    out = subprocess.run(run + ["--include", "Readme.md", "--quiet"], cwd=REPO,
                         capture_output=True, text=True, check=True).stdout
    assert (tmp_path / NAME / "Readme.md").is_file()
    assert f"scripts/score.py {tmp_path / NAME / 'fish_only'}" in out
    listing = subprocess.run(run + ["--list"], cwd=REPO, capture_output=True, text=True,
                             check=True).stdout
    size = (SHARED / "Readme.md").stat().st_size
    assert f"ok {size:>10}  Readme.md" in listing and "-- " in listing
    assert TRIAL in listing and "180315988" in listing and "branch master" in listing
    bad = subprocess.run(run + ["--include", "nothing"], cwd=REPO, capture_output=True,
                         text=True)
    assert bad.returncode == 1 and "matches no file" in bad.stderr


@needs_data
def test_full_dataset(cache: Path, serve: Callable[..., Server]) -> None:
    srv = serve(range_ok=True)
    folder = fetch(NAME, base_url=srv.url, progress=False)
    assert dataset_path(NAME, verify=True) == folder
    for f in manifest()["files"]:
        assert sha256_file(folder / f["path"]) == f["sha256"], f["path"]
    n = len(srv.requests)
    assert n == len(manifest()["files"])
    fetch(NAME, base_url=srv.url, progress=False)
    assert len(srv.requests) == n
