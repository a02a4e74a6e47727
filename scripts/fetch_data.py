#!/usr/bin/env python
"""Download a public data set into the lure cache, verified by SHA-256.

    python scripts/fetch_data.py papaspyros2019            # into $LURE_DATA or ~/.cache/lure
    python scripts/fetch_data.py papaspyros2019 --dest DIR --include 'fish_only/*'
    python scripts/fetch_data.py papaspyros2019 --list     # files, sizes, upstream, citation

Interrupted runs can be restarted: verified files are skipped, partial ones resumed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lure.fetch import DATASETS, FetchError, data_home, fetch, get_dataset, usage_hint


def _list(name: str, dest: Path, base_url: str | None) -> None:
    ds = get_dataset(name)
    meta = ds.manifest()
    entries = ds.files()
    folder = dest / name
    for e in entries:
        mark = "ok" if (folder / e.path).is_file() else "--"
        print(f"{mark} {e.size:>10}  {e.path}")
    print(f"{len(entries)} files, {sum(e.size for e in entries) / 1e6:.1f} MB -> {folder}")
    print(f"upstream: {meta.get('repository', '')} (branch {meta.get('branch', '?')})")
    print(f"base URL: {ds.base_url(base_url)}")
    print(f"cite:     {meta.get('citation', '')}")
    print(f"DOI:      {meta.get('doi_badge', '')}")


def main(argv: list[str] | None = None) -> int:
    """Parse arguments, fetch (or list) the data set; return the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("name", choices=sorted(DATASETS), help="data set to download")
    ap.add_argument("--dest", type=Path, default=None,
                    help="cache root (default: $LURE_DATA or ~/.cache/lure)")
    ap.add_argument("--base-url", default=None,
                    help="download from this URL prefix instead of the upstream repository "
                         "(env LURE_PAPASPYROS_URL for papaspyros2019)")
    ap.add_argument("--force", action="store_true", help="download again even verified files")
    ap.add_argument("--list", action="store_true", help="list the files and exit")
    ap.add_argument("--include", action="append", metavar="GLOB",
                    help="only files whose relative path matches (repeatable)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    dest = args.dest.expanduser() if args.dest is not None else data_home()
    try:
        if args.list:
            _list(args.name, dest, args.base_url)
            return 0
        folder = fetch(args.name, dest=dest, base_url=args.base_url, force=args.force,
                       progress=not args.quiet, files=args.include)
    except FetchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\ninterrupted; rerun the same command to resume", file=sys.stderr)
        return 130
    print(usage_hint(args.name, folder))
    return 0


if __name__ == "__main__":
    sys.exit(main())
