"""The one place that decides how plant code is compiled.

Every function that runs at the plant rate is decorated with :func:`jit`. With
``NUMBA_DISABLE_JIT=1`` numba returns the plain Python function, so the same code runs
uncompiled for debugging and coverage.

* :func:`jit` compiles without numba's reference counting of arrays: code at the plant rate never
  allocates, and counting costs two atomic operations per array argument of every call (with
  it, 40 % of a plant step went on them).
  ``_nrt`` is a private numba option, so it is looked up at import and dropped if this numba
  does not take it (the code is then correct, only slower).
* :func:`jit_alloc` keeps it, for the few loops that allocate their scratch arrays.
* :func:`jit_inline` also inlines the function into its callers when numba compiles them, for the
  subsystem functions called once per plant step: a call copies every number of its parameter
  tuples (~160 for the whole plant's). Inlining the plant step itself, the driver or the small
  table lookups called from everywhere made the code larger and slower instead (measured).

Compiled code is cached on disk so that a new process starts in a second instead of
recompiling. Numba's cache checks only the source file of each function, not the files of the
functions it calls, so a change to (say) ``pmsm.py`` would leave a stale ``core.plant_step`` in
the cache. The cache therefore lives in a folder named by a hash of every compiled module's
source (under ``$NUMBA_CACHE_DIR/hev_env`` when that is set, else ``~/.cache/hev_env/numba``):
any change to any of them starts a fresh cache, so compiled code is never older than its source.

* A folder that cannot be written is not replaced by numba's fallback (``__pycache__`` beside
  the sources, where an edited source would meet old code): caching is off, with a warning.
* An index file that cannot be read (a truncated write, a full disk) would make every later
  run fail: the folder is discarded, with a warning naming it, and the code compiled afresh.
* Only the newest few folders of other source versions are kept.
"""

import hashlib
import io
import os
import pickletools
import shutil
import tempfile
import warnings
from pathlib import Path

import numba
from numba import njit

_PACKAGE = Path(__file__).resolve().parent.parent
_COMPILED_SOURCES = ("plant/*.py", "control/*.py", "units.py")  # everything compiled code imports


def _source_hash() -> str:
    digest = hashlib.sha1()
    for pattern in _COMPILED_SOURCES:
        for path in sorted(_PACKAGE.glob(pattern)):
            digest.update(str(path.relative_to(_PACKAGE)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


KEEP_OTHER_VERSIONS = 4


def _index_readable(path: Path) -> bool:
    """Whether this index file is whole (numba's format: a pickled version, then the pickled
    index): its two pickles are walked opcode by opcode to their end, without running them."""
    try:
        stream = io.BytesIO(path.read_bytes())
        for _ in pickletools.genops(stream):
            pass
        rest = stream.read()
        for _ in pickletools.genops(io.BytesIO(rest)):
            pass
        return True
    except (ValueError, OSError):  # truncated or garbled: genops stops before a STOP opcode
        return False


def _cache_folder() -> Path | None:
    """The cache folder of this source version, checked; None when caching must be off."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        base = Path(os.environ["NUMBA_CACHE_DIR"]) / "hev_env"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "hev_env" / "numba"
    folder = base / _source_hash()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder):
            pass
    except OSError as exc:
        warnings.warn(f"hev_env: compiled code is not cached ({folder} cannot be written: {exc.strerror or exc}); "
                      "every new process compiles the plant again, about 20 s", stacklevel=2)
        return None
    broken = [p for p in folder.rglob("*.nbi") if not _index_readable(p)]
    if broken:
        warnings.warn(f"hev_env: discarding the compiled-code cache {folder} ({broken[0].name} cannot be read); "
                      "compiling afresh", stacklevel=2)
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True, exist_ok=True)
    others = sorted((p for p in base.iterdir() if p.is_dir() and p != folder), key=lambda p: p.stat().st_mtime)
    for old in others[:-KEEP_OTHER_VERSIONS] if len(others) > KEEP_OTHER_VERSIONS else []:
        shutil.rmtree(old, ignore_errors=True)
    return folder


CACHE_FOLDER = _cache_folder()
CACHE = CACHE_FOLDER is not None
if CACHE:
    numba.config.CACHE_DIR = str(CACHE_FOLDER)


def compiles_first() -> bool:
    """Whether the first run of this process compiles the plant (no cached code for these
    sources, or caching off): about 20 s, worth telling a user who is waiting."""
    if numba.config.DISABLE_JIT:
        return False
    return not CACHE or not any(CACHE_FOLDER.rglob("*.nbi"))


def takes_nrt_option() -> bool:
    """Whether this numba knows the private ``_nrt`` option (looked up, not compiled: a probe
    compile would cost half a second per import). Should a release drop or rename it, the plant
    falls back to reference counting: correct, only slower."""
    try:
        from numba.core.options import DefaultOptions

        return hasattr(DefaultOptions, "_nrt")
    except ImportError:
        return False


NO_REFCOUNT = {"_nrt": False} if takes_nrt_option() else {}

# error_model="numpy" lets 0/0 give NaN instead of raising, which the plant's own checks report.
jit_alloc = njit(cache=CACHE, error_model="numpy", fastmath=False)
jit = njit(cache=CACHE, error_model="numpy", fastmath=False, **NO_REFCOUNT)
jit_inline = njit(cache=CACHE, error_model="numpy", fastmath=False, inline="always", **NO_REFCOUNT)

# Loops over independent items (the batched environment's vehicles, the DP's SOC points) share
# the cores with prange, on numba's default threading layer: TBB if installed, else OpenMP, else
# numba's work queue. OpenMP runs the batched environment's step twice as fast as the work queue
# (scripts/bench_env.py with 16 vehicles on 2 cores, one session: 28,000 against 14,100 env steps/s), but GNU
# OpenMP's threads do not survive a fork: a process forked from one that already ran a parallel
# region stops with numba's message "fork() called from a process already using GNU OpenMP".
# The project's own process pools therefore start their workers with forkserver (as SB3's
# SubprocVecEnv does); a user who must fork sets NUMBA_THREADING_LAYER=workqueue.
jit_parallel = njit(cache=CACHE, error_model="numpy", fastmath=False, parallel=True)


def entry_point(dispatcher, args):
    """The compiled entry point of ``dispatcher`` for the types of ``args``, compiling it if needed.

    numba types every argument of every call: for the nested parameter tuples of the plant that
    takes tens of microseconds, as long as a hundred plant steps. Code that calls one function
    many times with arguments of the same types looks its entry point up once and calls that.
    The caller must keep passing arguments of exactly these types. Under NUMBA_DISABLE_JIT,
    the plain function."""
    if not hasattr(dispatcher, "overloads"):
        return dispatcher
    signature = tuple(numba.typeof(a) for a in args)
    if signature not in dispatcher.overloads:
        dispatcher.compile(signature)
    return dispatcher.overloads[signature].entry_point
