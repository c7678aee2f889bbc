"""Real datasets: found under ``$DECALMAPS_DATA``, else downloaded once from their public source.

No third-party data is shipped with the package. Each file is named by its path relative to
the data folder (``meshes/stanford-bunny.obj``); with ``DECALMAPS_DATA`` unset or lacking the file,
it is fetched from the source recorded here into ``~/.cache/decalmaps`` and checked against
its SHA-256. Sources and licences: docs/data.md.
"""

from __future__ import annotations

import hashlib
import os
import urllib.request
from pathlib import Path

from ..core.errors import DecalmapsError

__all__ = ["data_path", "REGISTRY"]

_RAW = "https://raw.githubusercontent.com/{repo}/{commit}/{path}"

#: relative path -> (repository, commit, path in the repository, sha256)
REGISTRY = {
    "meshes/stanford-bunny.obj": ("alecjacobson/common-3d-test-models", "8a4f8642acaf43f9cd7b67858a1502e1055ef202",
                                  "data/stanford-bunny.obj",
                                  "1eb35d1e21ce99e5ce911353b6be278990713448dd9e8f5c9387f9de39b32205"),
    "meshes/bunny-3k.obj": ("odedstein/meshes", "835213277571d625722d25880c9c3010c6f45a5a", "objects/bunny/bunny.obj",
                            "d97f4aa37c2f3bfb14eceb3d06ac1f466062dc45f08e019bfbae9704c28654b6"),
    "meshes/bumpy.off": ("libigl/libigl-tutorial-data", "c1f9ede366d02e3531ecbaec5e3769312f31cccd", "bumpy.off",
                         "03d8c8ab6f80616b3615d7432f6d390c4ade3e9aacc4cc65d5cb2594b3809101"),
    "meshes/aneurysm-artery.vtp": ("KVSlab/VaMPy", "9b4bd9de58e3ab6870cf7a87c5f0f5724a761707", "models/artery/artery.vtp",
                                   "475e8df73ecdd5be6d1284ae4077f16d444ef49723b6ded2812ba61f7539f1d9"),
}


def _sha256(p: Path) -> str:
    h = hashlib.sha256()
    with open(p, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def data_path(name: str, *, download: bool = True) -> Path:
    """Local path of dataset file ``name`` (relative to the data folder).

    Examples
    --------
    >>> data_path("meshes/bumpy.off")  # doctest: +SKIP
    PosixPath('.../shared/data/meshes/bumpy.off')
    """
    root = os.environ.get("DECALMAPS_DATA")
    if root:
        p = Path(root) / name
        if p.exists():
            return p
    if name not in REGISTRY:
        where = f"$DECALMAPS_DATA={root}" if root else "$DECALMAPS_DATA (unset)"
        raise DecalmapsError(f"dataset file {name!r} not found in {where} and not downloadable")
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "decalmaps" / name
    repo, commit, path, sha = REGISTRY[name]
    if cache.exists() and _sha256(cache) == sha:
        return cache
    if not download:
        raise DecalmapsError(f"dataset file {name!r} not found (set DECALMAPS_DATA)")
    url = _RAW.format(repo=repo, commit=commit, path=path)
    cache.parent.mkdir(parents=True, exist_ok=True)
    tmp = cache.with_suffix(cache.suffix + ".part")
    print(f"decalmaps: downloading {url}", flush=True)
    try:
        urllib.request.urlretrieve(url, tmp)
    except OSError as exc:
        raise DecalmapsError(f"could not download {name!r} from {url}: {exc} (or set DECALMAPS_DATA)") from exc
    got = _sha256(tmp)
    if got != sha:
        tmp.unlink()
        raise DecalmapsError(f"checksum mismatch for {name!r}: expected {sha}, got {got}")
    tmp.replace(cache)
    return cache
