"""The C compiler: finding it, compiling shared libraries, and the on-disk cache.

The compiler is ``$CC`` (default ``cc``), or the one named by the caller; a
name that resolves to no executable means "no compiler" (:func:`find_compiler`
returns None) and callers write sources without checking them.

Flags. Every object is compiled with ``-fPIC -fno-semantic-interposition
-std=c99 -ffp-contract=off`` plus an optimisation level: ``-ffp-contract=off``
forbids fused multiply-adds, so the compiled code rounds exactly as CasADi's
virtual machine does and the two agree to the last bit on this machine;
``-fno-semantic-interposition`` lets a library call (and inline) its own
CasADi helpers (``casadi_sq``, ``casadi_fmin``, ...) directly instead of
through the PLT (about 3,400 calls per clearance time point; the same
results, measured in ``benchmarks/bench_kernels.py``). Large sources (above
``LARGE_SOURCE_BYTES``: Jacobians, outputs, the trajectory) get ``-O1``:
``-O2`` doubles or triples their compile time (jac_f_p: 10 s -> 28 s) for no
measured run-time gain; the right-hand side and the step get ``-O2``.

Cache. Compiled libraries live in ``$SEPCASADI_CACHE``, else
``$XDG_CACHE_HOME/sepcasadi``, else ``~/.cache/sepcasadi``, named by a SHA-256
of the compiler's identity, the flags and every source text, so a second run
with the same model does not compile again. A file name is predictable, so
the name alone is never trusted:

- the folder is created mode 0700; one owned by another user, or writable
  by group or others, is refused (:class:`~sepcasadi.errors.ProblemError`
  naming it: a library from there would run as you);
- beside each library a manifest ``<library>.sha256.json`` records, at build
  time, the full key (the sources' hash) and the SHA-256 and size of the
  library file; before a library is used its manifest must name the expected
  key and its bytes must hash to the recorded digest. A missing, truncated,
  replaced or foreign library (another model's under this name) is rebuilt,
  with a one-line notice on stderr;
- libraries are built in a private temporary folder inside the cache and
  renamed into place, so concurrent processes never load a half-written file.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from sepcasadi.errors import CompileError, ProblemError

BASE_FLAGS: tuple[str, ...] = ("-fPIC", "-fno-semantic-interposition", "-std=c99",
                               "-ffp-contract=off")
FAST_OPT = "-O2"
LARGE_OPT = "-O1"
LARGE_SOURCE_BYTES = 200_000  # C sources above this size get LARGE_OPT
STALE_S = 86_400.0  # temporary build files in the cache older than this are removed


@dataclass(frozen=True)
class Compiler:
    """A resolved C compiler.

    Attributes
    ----------
    name
        What was asked for (``$CC`` or the caller's name).
    path
        The executable it resolved to.
    version
        First line of ``path --version`` (part of the cache key).
    """

    name: str
    path: str
    version: str

    def flags(self, opt: str) -> list[str]:
        """Full flag list for ``opt`` (an optimisation level, or several flags
        separated by spaces, e.g. ``"-O3 -march=native"``)."""
        return [*opt.split(), *BASE_FLAGS]


def requested_compiler(name: str | None = None) -> str:
    """The compiler name that would be looked up: ``name``, else ``$CC``, else ``cc``."""
    return name or os.environ.get("CC") or "cc"


def find_compiler(name: str | None = None) -> Compiler | None:
    """The compiler ``name`` (default ``$CC``, else ``cc``), or None if it does not exist."""
    wanted = requested_compiler(name)
    path = shutil.which(wanted)
    if path is None:
        return None
    try:
        out = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    lines = (out.stdout or out.stderr).splitlines()
    return Compiler(wanted, path, lines[0] if lines else "")


def _run(cmd: Sequence[str], cwd: Path | None = None) -> None:
    proc = subprocess.run(list(cmd), cwd=cwd, capture_output=True, text=True)
    if proc.returncode != 0:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-8:])
        raise CompileError(f"{' '.join(cmd)} failed (status {proc.returncode}):\n{tail}")


def compile_shared(compiler: Compiler, sources: Mapping[Path, str], out: Path,
                   jobs: int | None = None) -> None:
    """Compile ``sources`` (path -> optimisation flag) in parallel and link ``out``.

    Raises
    ------
    CompileError
        A compile or the link failed.
    """
    jobs = jobs or max(1, min(len(sources), os.cpu_count() or 1))
    objects = {src: src.with_suffix(".o") for src in sources}

    def one(src: Path) -> None:
        _run([compiler.path, *compiler.flags(sources[src]), "-c", str(src), "-o",
              str(objects[src])])

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for fut in [pool.submit(one, src) for src in sources]:
            fut.result()
    _run([compiler.path, "-shared", "-o", str(out), *map(str, objects.values()), "-lm"])


def opt_for(text: str) -> str:
    """Optimisation flag for a C source of this text (by size)."""
    return LARGE_OPT if len(text) > LARGE_SOURCE_BYTES else FAST_OPT


def cache_dir() -> Path:
    """Folder of compiled libraries (created and checked by :func:`secure_cache_dir`)."""
    if os.environ.get("SEPCASADI_CACHE"):
        return Path(os.environ["SEPCASADI_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "sepcasadi"


def secure_cache_dir() -> Path:
    """:func:`cache_dir`, created mode 0700, if it is safe to load libraries from.

    Raises
    ------
    ProblemError
        The folder is not a folder, is owned by another user, or is writable
        by group or others.
    """
    root = cache_dir()
    hint = "set SEPCASADI_CACHE to a folder of your own (mode 0700)"
    try:
        root.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = os.stat(root)
    except OSError as exc:
        raise ProblemError(f"cache folder {root}: cannot create it ({exc.strerror}); {hint}"
                           ) from None
    if not stat.S_ISDIR(st.st_mode):
        raise ProblemError(f"cache folder {root}: not a folder; {hint}")
    if st.st_uid != os.geteuid():
        raise ProblemError(f"cache folder {root}: owned by uid {st.st_uid}, not by you "
                           f"(uid {os.geteuid()}); refusing to load libraries from it; {hint}")
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        raise ProblemError(f"cache folder {root}: writable by others (mode "
                           f"{stat.S_IMODE(st.st_mode):04o}); refusing to load libraries "
                           f"from it; chmod 700 it or {hint}")
    return root


def source_key(compiler: Compiler, sources: Mapping[str, tuple[str, str]]) -> str:
    """SHA-256 of the compiler, the flags and the sources (name -> (text, opt))."""
    h = hashlib.sha256()
    h.update(f"{compiler.path}\n{compiler.version}\n{' '.join(BASE_FLAGS)}\n".encode())
    for name in sorted(sources):
        text, opt = sources[name]
        h.update(f"{name}\n{opt}\n{len(text)}\n".encode())
        h.update(text.encode())
    return h.hexdigest()


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def manifest_path(library: Path) -> Path:
    """The manifest recorded beside a cached library."""
    return library.with_name(library.name + ".sha256.json")


def _notice(library: Path, why: str) -> None:
    print(f"sepcasadi: notice: cached library {library.name} {why}; rebuilding it",
          file=sys.stderr)


def verified_library(library: Path, key: str) -> bool:
    """Whether ``library`` is the cache entry built for ``key``, byte for byte.

    False, with a one-line notice on stderr, if the library exists but its
    manifest is missing or names another key, or the file's size or SHA-256
    differ from those recorded at build time (truncated, replaced or planted);
    False silently if there is no library.
    """
    if not library.exists():
        return False
    try:
        manifest = json.loads(manifest_path(library).read_text())
        st = os.stat(library)
    except (OSError, ValueError):
        _notice(library, "has no valid manifest")
        return False
    if not isinstance(manifest, dict) or manifest.get("key") != key:
        _notice(library, "was built from other sources")
        return False
    if (not stat.S_ISREG(st.st_mode) or st.st_uid != os.geteuid()
            or st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)):
        _notice(library, "is not a private file of yours")
        return False
    if manifest.get("size") != st.st_size or manifest.get("sha256") != file_digest(library):
        _notice(library, "does not match the digest recorded when it was built")
        return False
    return True


def install_library(built: Path, target: Path, key: str) -> None:
    """Move the library ``built`` to ``target`` with its manifest (digest, size, ``key``)."""
    os.chmod(built, 0o700)
    record = {"key": key, "sha256": file_digest(built), "size": os.stat(built).st_size,
              "library": target.name}
    tmp = target.with_name(f".{target.name}.{os.getpid()}.json")
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    os.chmod(tmp, 0o600)
    os.replace(built, target)
    os.replace(tmp, manifest_path(target))


def _clean_stale_builds(root: Path) -> None:
    """Remove build folders and temporary files a killed process left (older than a day)."""
    cutoff = time.time() - STALE_S
    for path in root.glob(".*"):
        with contextlib.suppress(OSError):
            if path.lstat().st_mtime < cutoff:
                if path.is_dir() and not path.is_symlink():
                    shutil.rmtree(path)
                else:
                    path.unlink()


def cached_library(compiler: Compiler, stem: str,
                   sources: Mapping[str, tuple[str, str]]) -> tuple[Path, bool]:
    """Path of the shared library built from ``sources``, compiling only on a cache miss.

    The library is used only if :func:`verified_library` accepts it;
    otherwise it is rebuilt.

    Parameters
    ----------
    compiler
        The compiler to use.
    stem
        Name prefix of the library file.
    sources
        File name -> (C text, optimisation flag).

    Returns
    -------
    path, compiled
        The library, and whether this call compiled it (False: cache hit).

    Raises
    ------
    ProblemError
        The cache folder is unsafe (:func:`secure_cache_dir`).
    CompileError
        Compiling failed.
    """
    root = secure_cache_dir()
    key = source_key(compiler, sources)
    target = root / f"{stem}-{key[:24]}.so"
    if verified_library(target, key):
        return target, False
    _clean_stale_builds(root)
    with tempfile.TemporaryDirectory(prefix=f".{stem}-", dir=root) as tmp:
        folder = Path(tmp)
        paths = {}
        for name, (text, opt) in sources.items():
            (folder / name).write_text(text)
            paths[folder / name] = opt
        lib = folder / "lib.so"
        compile_shared(compiler, paths, lib)
        install_library(lib, target, key)
    return target, True


def aliased_library(stem: str, key: str, make: Callable[[], Path]) -> Path:
    """A verified cache entry ``<stem>-<key[:24]>.so`` under a cheap key of the caller's.

    On a miss (or a failed verification) ``make()`` returns a library (for
    example from :func:`cached_library`), which is copied under the alias with
    its own manifest.
    """
    target = secure_cache_dir() / f"{stem}-{key[:24]}.so"
    if verified_library(target, key):
        return target
    lib = make()
    tmp = target.with_name(f".{target.name}.{os.getpid()}")
    shutil.copyfile(lib, tmp)
    install_library(tmp, target, key)
    return target


def run_make(folder: Path, compiler: Compiler, targets: Sequence[str] = ("all",),
             jobs: int | None = None) -> None:
    """Run ``make`` in ``folder`` with this compiler (``CC=...`` on the command line).

    Raises
    ------
    CompileError
        make is missing or failed.
    """
    make = shutil.which("make")
    if make is None:
        raise CompileError("make not found")
    jobs = jobs or max(1, os.cpu_count() or 1)
    _run([make, "-j", str(jobs), f"CC={compiler.path}", "CFLAGS=", *targets], cwd=folder)
