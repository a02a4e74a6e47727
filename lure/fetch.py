"""Download public data sets into a local cache, verified against a SHA-256 manifest.

The cache root is ``$LURE_DATA`` if set, else ``~/.cache/lure``; a data set lands in
``<root>/<name>/`` with the upstream relative paths. Each file streams to ``<file>.part``
(resumed with an HTTP Range request when the server honours it), is checked for size and
SHA-256, then atomically renamed. Files already present with the right hash are skipped.
"""

from __future__ import annotations

import fnmatch
import hashlib
import http.client
import json
import os
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

MANIFEST_DIR = Path(__file__).resolve().parents[1] / "data" / "manifests"
CHUNK = 1 << 16
RETRIES = 3
TIMEOUT = 30.0
BACKOFF = 1.0
USER_AGENT = "lure-fetch/0.1 (+https://github.com/epfl-mobots/plos_one_experiments)"


class FetchError(RuntimeError):
    """A data set could not be downloaded (network failure, unknown name, bad reply)."""


class ChecksumError(FetchError):
    """A downloaded file does not have the size or SHA-256 recorded in the manifest."""

    def __init__(self, path: str, expected: str, actual: str):
        self.path, self.expected, self.actual = path, expected, actual
        super().__init__(f"{path}: checksum mismatch: expected {expected}, got {actual} "
                         "(the partial file was deleted; rerun to retry, or check --base-url)")


@dataclass(frozen=True)
class FileEntry:
    """One file of a data set: relative path, size in bytes, SHA-256 hex digest."""

    path: str
    size: int
    sha256: str


@dataclass(frozen=True)
class Dataset:
    """A registered data set: its manifest file and the env var overriding its base URL."""

    name: str
    manifest_file: str
    url_env: str

    def manifest(self) -> dict[str, Any]:
        """The parsed manifest (metadata plus the ``files`` list)."""
        path = MANIFEST_DIR / self.manifest_file
        if not path.is_file():
            raise FetchError(f"manifest {path} not found (is the repo checkout complete?)")
        return json.loads(path.read_text(encoding="utf-8"))

    def files(self) -> list[FileEntry]:
        """Every file of the data set, as listed in the manifest."""
        return [FileEntry(f["path"], int(f["size"]), f["sha256"])
                for f in self.manifest()["files"]]

    def base_url(self, override: str | None = None) -> str:
        """The download base URL: ``override``, else ``$url_env``, else the manifest's."""
        url = override or os.environ.get(self.url_env) or self.manifest()["base_url"]
        return url if url.endswith("/") else url + "/"


DATASETS: dict[str, Dataset] = {
    "papaspyros2019": Dataset("papaspyros2019", "papaspyros2019.json", "LURE_PAPASPYROS_URL"),
}


def data_home() -> Path:
    """The cache root: ``$LURE_DATA`` if set, else ``~/.cache/lure``."""
    env = os.environ.get("LURE_DATA")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "lure"


def get_dataset(name: str) -> Dataset:
    """The registered data set ``name`` (FetchError listing the known names otherwise)."""
    try:
        return DATASETS[name]
    except KeyError:
        raise FetchError(f"unknown data set {name!r}; known: {', '.join(sorted(DATASETS))}") \
            from None


def sha256_file(path: str | Path) -> str:
    """SHA-256 hex digest of a file, read in chunks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 20):
            h.update(chunk)
    return h.hexdigest()


def select_files(entries: list[FileEntry], files: Iterable[str] | None) -> list[FileEntry]:
    """Entries whose path equals or fnmatch-es one of ``files`` (all if None)."""
    if files is None:
        return list(entries)
    patterns = list(files)
    chosen = []
    for pat in patterns:
        hits = [e for e in entries if e.path == pat or fnmatch.fnmatchcase(e.path, pat)]
        if not hits:
            raise FetchError(f"{pat!r} matches no file of the manifest")
        chosen.extend(e for e in hits if e not in chosen)
    return chosen


def _is_complete(path: Path, entry: FileEntry, verify: bool = True) -> bool:
    if not path.is_file() or path.stat().st_size != entry.size:
        return False
    return not verify or sha256_file(path) == entry.sha256


def dataset_path(name: str, dest: str | Path | None = None, verify: bool = False) -> Path | None:
    """The folder of a complete local copy of ``name`` under ``dest`` (default cache), else None.

    Checks that every manifest file exists with the right size (and hash if ``verify``).
    """
    ds = get_dataset(name)
    folder = Path(dest).expanduser() if dest is not None else data_home()
    folder = folder / ds.name
    ok = all(_is_complete(folder / e.path, e, verify) for e in ds.files())
    return folder if ok else None


class _Transient(Exception):
    """A retryable failure (short read, reset connection, 5xx)."""


def _part_size(part: Path, entry: FileEntry) -> int:
    """Bytes already in ``part`` worth keeping (0 after deleting a useless part file)."""
    if not part.exists():
        return 0
    size = part.stat().st_size
    if size > entry.size or (size == entry.size and sha256_file(part) != entry.sha256):
        part.unlink()
        return 0
    return size


def _download_once(url: str, part: Path, entry: FileEntry, bar: tqdm, timeout: float) -> None:
    """One attempt: resume or (re)start ``part`` until it holds ``entry.size`` bytes."""
    offset = _part_size(part, entry)
    if offset == entry.size:
        return
    headers = {"User-Agent": USER_AGENT}
    if offset:
        headers["Range"] = f"bytes={offset}-"
    req = urllib.request.Request(url, headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=timeout) as resp:
            status = getattr(resp, "status", None) or resp.getcode() or 200
            content_range = resp.headers.get("Content-Range", "") if resp.headers else ""
            mode = "wb"
            if offset and status == 206:
                if not content_range.startswith(f"bytes {offset}-"):
                    part.unlink()
                    bar.update(-offset)
                    raise _Transient(f"unexpected Content-Range {content_range!r}")
                mode = "ab"
                total = content_range.rpartition("/")[2]
            else:  # a whole file (the server may have ignored the Range request)
                bar.update(-offset)
                offset = 0
                total = resp.headers.get("Content-Length", "") if resp.headers else ""
            if total.isdigit() and int(total) != entry.size:
                part.unlink(missing_ok=True)
                raise ChecksumError(entry.path, f"{entry.size} bytes",
                                    f"{total} bytes (size announced by the server)")
            with open(part, mode) as f:
                while chunk := resp.read(CHUNK):
                    f.write(chunk)
                    offset += len(chunk)
                    bar.update(len(chunk))
                    if offset > entry.size:
                        break
    except urllib.error.HTTPError as exc:
        if exc.code == 416:  # range not satisfiable: the part file is useless
            part.unlink(missing_ok=True)
            bar.update(-offset)
            raise _Transient("HTTP 416, restarting the file") from exc
        if exc.code >= 500 or exc.code in (408, 429):
            raise _Transient(f"HTTP {exc.code}") from exc
        raise FetchError(f"{entry.path}: HTTP {exc.code} {exc.reason} for {url}") from exc
    except (urllib.error.URLError, http.client.HTTPException, ConnectionError,
            TimeoutError) as exc:
        raise _Transient(str(getattr(exc, "reason", exc)) or type(exc).__name__) from exc
    if offset < entry.size:
        raise _Transient(f"connection closed after {offset} of {entry.size} bytes")


def _download(url: str, part: Path, entry: FileEntry, bar: tqdm, retries: int,
              timeout: float, backoff: float) -> None:
    """Download with up to ``retries`` attempts and exponential backoff between them."""
    for attempt in range(1, retries + 1):
        try:
            _download_once(url, part, entry, bar, timeout)
            return
        except _Transient as exc:
            if attempt == retries:
                raise FetchError(f"{entry.path}: download failed after {retries} tries "
                                 f"({exc}) from {url}; rerun to resume") from exc
            bar.write(f"{entry.path}: {exc}; retry {attempt}/{retries - 1}", file=sys.stderr)
            time.sleep(backoff * 2 ** (attempt - 1))


def fetch(name: str, dest: str | Path | None = None, base_url: str | None = None,
          force: bool = False, progress: bool = True, files: Iterable[str] | None = None,
          retries: int = RETRIES, timeout: float = TIMEOUT, backoff: float = BACKOFF) -> Path:
    """Download data set ``name`` into ``<dest or data_home()>/<name>`` and return that folder.

    ``files`` restricts to manifest paths or glob patterns; ``force`` downloads again even
    files already verified. Raises FetchError (or ChecksumError on a hash mismatch).
    """
    ds = get_dataset(name)
    entries = select_files(ds.files(), files)
    url = ds.base_url(base_url)
    root = (Path(dest).expanduser() if dest is not None else data_home()) / ds.name
    todo: list[tuple[FileEntry, Path, Path]] = []
    initial = 0
    for e in entries:
        target = root / e.path
        part = target.with_name(target.name + ".part")
        if force:
            part.unlink(missing_ok=True)
        if force or not _is_complete(target, e):
            todo.append((e, target, part))
            initial += _part_size(part, e)
    with tqdm(total=sum(e.size for e, _, _ in todo), initial=initial, unit="B", unit_scale=True,
              unit_divisor=1024, desc=ds.name, disable=not progress or not todo) as bar:
        for e, target, part in todo:
            bar.set_postfix_str(e.path, refresh=False)
            target.parent.mkdir(parents=True, exist_ok=True)
            file_url = url + urllib.parse.quote(e.path)
            _download(file_url, part, e, bar, retries, timeout, backoff)
            size = part.stat().st_size
            actual = sha256_file(part)
            if size != e.size or actual != e.sha256:
                part.unlink()
                if size != e.size:
                    raise ChecksumError(e.path, f"{e.size} bytes", f"at least {size} bytes")
                raise ChecksumError(e.path, e.sha256, actual)
            os.replace(part, target)
    return root


def usage_hint(name: str, folder: Path) -> str:
    """A few lines telling where a fetched data set is and how to use it."""
    ds = get_dataset(name)
    meta = ds.manifest()
    entries = ds.files()
    present = sum((folder / e.path).is_file() for e in entries)
    groups = sorted({e.path.split("/")[0] for e in entries if "/" in e.path})
    example = folder / ("fish_only" if "fish_only" in groups else (groups or [""])[0])
    lines = [f"{name}: {present} of {len(entries)} files in {folder}"]
    lines += [f"  {folder / g}" for g in groups]
    lines += ["Use it, e.g.:", f"  python scripts/score.py {example}"]
    if folder.parent.resolve() != data_home().resolve():
        lines.append(f"  export LURE_DATA={folder.parent}   # so lure finds it by name")
    lines += [f"Please cite: {meta.get('citation', '')}", f"Data DOI: {meta.get('doi_badge', '')}"]
    return "\n".join(lines)
