"""Find, build or fetch the WordNet corpus that PARSEC's similarity matching reads through NLTK.

Standard library only at import time: nltk is imported inside the functions that need it, so
``find_wordnet()`` is cheap enough for ``coachbot doctor`` and the app's start-up.

Where WordNet comes from, in order:

1. an NLTK ``corpora/wordnet`` directory (or ``corpora/wordnet.zip``) under one of NLTK's search
   paths that already holds every file ``WordNetCorpusReader`` opens;
2. Debian's ``wordnet-base`` and ``wordnet-sense-index`` packages (``/usr/share/wordnet``),
   installed with apt-get when allowed and possible, copied into
   ``<sys.prefix>/nltk_data/corpora/wordnet`` together with the ``lexnames`` file that Debian
   does not ship;
3. ``nltk.download('wordnet')``, which needs the internet and so fails fast where there is none.

``python -m coachbot.wordnet_setup`` runs all of this and prints one line. It exits 0 even when
WordNet is missing (PARSEC then degrades to exact matches) unless ``CI`` is set to a true value.

NLTK reader quirks worth knowing (nltk 3.9/3.10):

* ``WordNetCorpusReader(root, None)`` maps sense keys to WordNet 3.0 while it is constructed, and
  for that it looks up a corpus named ``wordnet`` through ``nltk.data.path``. A corpus outside
  NLTK's search paths therefore only loads when its ``nltk_data`` root is on ``nltk.data.path``;
  keep the ``<root>/corpora/wordnet`` layout and use :func:`load_wordnet`.
* nltk 3.10's path sandbox (``nltk.pathsec``) refuses to open files outside ``nltk.data.path``
  (and a world-writable ``/tmp`` is not trusted), which is another reason to add the root.
* Passing ``omw_reader=None`` warns that multilingual functions are unavailable; harmless.
"""

from __future__ import annotations

import argparse
import contextlib
import gzip
import io
import os
import re
import shutil
import socket
import subprocess
import sys
import warnings
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

#: Every file nltk's WordNetCorpusReader opens (its ``_FILES``).
REQUIRED_FILES: tuple[str, ...] = (
    "lexnames",
    "cntlist.rev",
    "index.sense",
    "index.adj",
    "index.adv",
    "index.noun",
    "index.verb",
    "data.adj",
    "data.adv",
    "data.noun",
    "data.verb",
    "adj.exc",
    "adv.exc",
    "noun.exc",
    "verb.exc",
)

#: What Debian ships in /usr/share/wordnet for those (everything but ``lexnames``).
DEBIAN_FILES: tuple[str, ...] = tuple(f for f in REQUIRED_FILES if f != "lexnames")
DEBIAN_DIR = Path("/usr/share/wordnet")
DEBIAN_PACKAGES: tuple[str, ...] = ("wordnet-base", "wordnet-sense-index")
LEXNAMES_MANPAGE = Path("/usr/share/man/man5/lexnames.5WN.gz")
DEBIAN_COPYRIGHT = Path("/usr/share/doc/wordnet-base/copyright")

FIX = "apt-get install wordnet-base wordnet-sense-index && make setup"

#: WordNet 3.0's lexicographer files, numbered by position (lexnames(5WN)); the second field is
#: the syntactic category: 1 noun, 2 verb, 3 adjective, 4 adverb.
LEXNAMES: tuple[tuple[str, int], ...] = (
    ("adj.all", 3),
    ("adj.pert", 3),
    ("adv.all", 4),
    ("noun.Tops", 1),
    ("noun.act", 1),
    ("noun.animal", 1),
    ("noun.artifact", 1),
    ("noun.attribute", 1),
    ("noun.body", 1),
    ("noun.cognition", 1),
    ("noun.communication", 1),
    ("noun.event", 1),
    ("noun.feeling", 1),
    ("noun.food", 1),
    ("noun.group", 1),
    ("noun.location", 1),
    ("noun.motive", 1),
    ("noun.object", 1),
    ("noun.person", 1),
    ("noun.phenomenon", 1),
    ("noun.plant", 1),
    ("noun.possession", 1),
    ("noun.process", 1),
    ("noun.quantity", 1),
    ("noun.relation", 1),
    ("noun.shape", 1),
    ("noun.state", 1),
    ("noun.substance", 1),
    ("noun.time", 1),
    ("verb.body", 2),
    ("verb.change", 2),
    ("verb.cognition", 2),
    ("verb.communication", 2),
    ("verb.competition", 2),
    ("verb.consumption", 2),
    ("verb.contact", 2),
    ("verb.creation", 2),
    ("verb.emotion", 2),
    ("verb.motion", 2),
    ("verb.perception", 2),
    ("verb.possession", 2),
    ("verb.social", 2),
    ("verb.stative", 2),
    ("verb.weather", 2),
    ("adj.ppl", 3),
)

_CATEGORY = {"noun": 1, "verb": 2, "adj": 3, "adv": 4}
_DOWNLOAD_TIMEOUT_S = 10.0
_APT_TIMEOUT_S = 900


@dataclass(frozen=True)
class WordNetStatus:
    """Where WordNet is, or why it is not.

    Attributes:
        ok: True when a complete corpus is available.
        path: The corpus directory (or ``wordnet.zip``), when ok.
        source: ``"nltk_data"`` (found), ``"debian"`` (built from Debian's files),
            ``"download"`` (fetched by nltk) or ``"missing"``.
        message: One line for a person: where it is, or that it is unavailable and the fix.
    """

    ok: bool
    path: str | None
    source: str
    message: str


class WordNetSetupError(Exception):
    """Building or loading a corpus failed; the message says which file or step."""


# --------------------------------------------------------------------------------------------
# Finding


def truthy(value: str | None) -> bool:
    """Whether an environment value such as ``CI`` means yes (``1``, ``true``, ``yes``...)."""
    return value is not None and value.strip().lower() not in ("", "0", "false", "no", "off", "n")


def nltk_search_paths() -> list[Path]:
    """NLTK's data search paths, in NLTK's order, without importing nltk.

    When ``nltk.data`` is already imported its live ``path`` list is used (it may have been
    extended at run time); otherwise the list is computed the way nltk computes it on POSIX.
    """
    data = sys.modules.get("nltk.data")
    raw: list[str] = []
    if data is not None and isinstance(getattr(data, "path", None), list):
        raw = [str(getattr(p, "path", p)) for p in data.path]
    else:
        raw += [os.path.expanduser(d) for d in os.environ.get("NLTK_DATA", "").split(os.pathsep) if d]
        if os.path.expanduser("~/") != "~/":
            raw.append(os.path.expanduser("~/nltk_data"))
        raw += [
            os.path.join(sys.prefix, "nltk_data"),
            os.path.join(sys.prefix, "share", "nltk_data"),
            os.path.join(sys.prefix, "lib", "nltk_data"),
            "/usr/share/nltk_data",
            "/usr/local/share/nltk_data",
            "/usr/lib/nltk_data",
            "/usr/local/lib/nltk_data",
        ]
    seen: set[str] = set()
    out: list[Path] = []
    for p in raw:
        if p and p not in seen:
            seen.add(p)
            out.append(Path(p))
    return out


def corpus_problem(path: str | Path) -> str | None:
    """What a ``corpora/wordnet`` dir or ``wordnet.zip`` lacks, or None when it is complete."""
    path = Path(path)
    try:
        if path.is_dir():
            missing = []
            for name in REQUIRED_FILES:
                f = path / name
                if not f.is_file() or f.stat().st_size == 0:
                    missing.append(name)
        elif path.is_file() and path.suffix == ".zip":
            with zipfile.ZipFile(path) as zf:
                sizes = {i.filename: i.file_size for i in zf.infolist()}
            missing = [n for n in REQUIRED_FILES if not sizes.get(f"wordnet/{n}")]
        else:
            return f"{path} does not exist"
    except (OSError, zipfile.BadZipFile) as exc:
        return f"{path} cannot be read ({exc})"
    if missing:
        return f"{path} lacks {', '.join(missing)}"
    return None


def find_wordnet(search_paths: Iterable[str | Path] | None = None) -> WordNetStatus:
    """Look for a complete NLTK WordNet corpus; fast, and never imports nltk.

    Args:
        search_paths: ``nltk_data`` roots to look under; NLTK's own search paths by default.
    """
    roots = [Path(p) for p in (nltk_search_paths() if search_paths is None else search_paths)]
    incomplete: list[str] = []
    for root in roots:
        for candidate in (root / "corpora" / "wordnet", root / "corpora" / "wordnet.zip"):
            if not candidate.exists():
                continue
            problem = corpus_problem(candidate)
            if problem is None:
                return WordNetStatus(True, str(candidate), "nltk_data", f"WordNet found at {candidate}")
            incomplete.append(problem)
    if incomplete:
        why = f"incomplete corpus: {incomplete[0]}"
    else:
        why = f"no corpora/wordnet under {len(roots)} NLTK data path(s)"
    return _missing(why)


def _missing(why: str) -> WordNetStatus:
    why = " ".join(why.split())  # one line, whatever the cause said
    return WordNetStatus(
        False,
        None,
        "missing",
        f"WordNet is unavailable ({why}); PARSEC will use exact matches only. Fix: {FIX}",
    )


# --------------------------------------------------------------------------------------------
# Building from Debian's files


def lexnames_text() -> str:
    """The ``lexnames`` file: 45 lines ``NN<TAB>name<TAB>category``."""
    return "".join(f"{i:02d}\t{name}\t{cat}\n" for i, (name, cat) in enumerate(LEXNAMES))


def lexnames_from_manpage(manpage: str | Path = LEXNAMES_MANPAGE) -> list[tuple[str, int]] | None:
    """The lexicographer file list as lexnames(5WN) gives it, or None without the man page.

    The man page's table has ``NN<TAB>name<TAB>description``; the category is the name's prefix.
    """
    manpage = Path(manpage)
    try:
        text = gzip.decompress(manpage.read_bytes()).decode("utf-8", "replace")
    except OSError:
        return None
    rows: list[tuple[str, int]] = []
    for line in text.splitlines():
        m = re.match(r"^(\d\d)\t\s*([a-z]+)\.(\w+)\s*\t", line)
        if m:
            if int(m.group(1)) != len(rows):
                raise WordNetSetupError(f"{manpage}: lexicographer file {m.group(1)} is out of order")
            rows.append((f"{m.group(2)}.{m.group(3)}", _CATEGORY[m.group(2)]))
    return rows or None


def debian_problem(src_dir: str | Path = DEBIAN_DIR) -> str | None:
    """What Debian's WordNet directory lacks for a corpus, or None when it has everything."""
    src_dir = Path(src_dir)
    missing = [n for n in DEBIAN_FILES if not (src_dir / n).is_file() or (src_dir / n).stat().st_size == 0]
    if len(missing) == len(DEBIAN_FILES):
        return f"no Debian WordNet files in {src_dir}"
    if missing:
        return f"{src_dir} lacks {', '.join(missing)}"
    return None


def build_from_debian(src_dir: str | Path, target_dir: str | Path) -> Path:
    """Make an NLTK WordNet corpus at ``target_dir`` from Debian's files in ``src_dir``.

    Files are copied, not symlinked (nltk's path sandbox and a later ``apt-get remove`` would
    both break links), and ``lexnames`` is written from :data:`LEXNAMES`. The corpus is built
    beside the target and renamed into place, so an interrupted build leaves no half corpus.
    ``target_dir`` should end in ``corpora/wordnet`` under an ``nltk_data`` root (see the module
    docstring for why NLTK needs that layout).

    Returns:
        The corpus directory.

    Raises:
        WordNetSetupError: ``src_dir`` lacks a file, or the target cannot be written.
    """
    src_dir, target_dir = Path(src_dir), Path(target_dir)
    problem = debian_problem(src_dir)
    if problem:
        raise WordNetSetupError(f"cannot build WordNet: {problem} (install {' and '.join(DEBIAN_PACKAGES)})")
    staging = target_dir.parent / f".{target_dir.name}.building-{os.getpid()}"
    try:
        target_dir.parent.mkdir(parents=True, exist_ok=True)
        if staging.exists():
            shutil.rmtree(staging)
        staging.mkdir()
        for name in DEBIAN_FILES:
            shutil.copyfile(src_dir / name, staging / name)
        (staging / "lexnames").write_text(lexnames_text(), encoding="utf-8")
        if DEBIAN_COPYRIGHT.is_file():
            shutil.copyfile(DEBIAN_COPYRIGHT, staging / "LICENSE")
        (staging / "README").write_text(
            f"WordNet 3.0 built by coachbot.wordnet_setup from {src_dir} "
            f"(Debian packages {', '.join(DEBIAN_PACKAGES)}); lexnames from lexnames(5WN).\n",
            encoding="utf-8",
        )
        for f in staging.iterdir():
            f.chmod(0o644)
        staging.chmod(0o755)
        if target_dir.exists() or target_dir.is_symlink():
            if target_dir.is_dir() and not target_dir.is_symlink():
                shutil.rmtree(target_dir)
            else:
                target_dir.unlink()
        os.replace(staging, target_dir)
    except OSError as exc:
        raise WordNetSetupError(f"cannot build WordNet at {target_dir}: {exc}") from exc
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
    return target_dir


# --------------------------------------------------------------------------------------------
# Loading and verifying with nltk


def _nltk_root(corpus_dir: Path) -> Path:
    """The ``nltk_data`` root holding ``corpora/wordnet``; the dir itself for other layouts."""
    if corpus_dir.parent.name == "corpora":
        return corpus_dir.parent.parent
    return corpus_dir


def load_wordnet(corpus_dir: str | Path):
    """Open a WordNet corpus directory with nltk's ``WordNetCorpusReader``.

    Puts the corpus's ``nltk_data`` root first on ``nltk.data.path`` (and leaves it there: the
    reader opens files lazily, and nltk 3.10 only opens files under ``nltk.data.path``).

    Raises:
        ImportError: nltk is not installed.
        WordNetSetupError: the corpus does not load.
    """
    import nltk  # noqa: PLC0415  (lazy on purpose)
    from nltk.corpus.reader.wordnet import WordNetCorpusReader  # noqa: PLC0415

    corpus_dir = Path(corpus_dir).resolve()
    root = str(_nltk_root(corpus_dir))
    if root not in nltk.data.path:
        nltk.data.path.insert(0, root)
    try:
        with warnings.catch_warnings():
            # "The multilingual functions are not available with this Wordnet version"
            warnings.simplefilter("ignore")
            return WordNetCorpusReader(str(corpus_dir), None)
    except Exception as exc:  # nltk raises LookupError, PermissionError, AssertionError...
        raise WordNetSetupError(f"nltk cannot load WordNet from {corpus_dir}: {type(exc).__name__}: {exc}") from exc


def verify_corpus(corpus_dir: str | Path) -> str | None:
    """Load the corpus with nltk and check it works: None when it does, else the problem.

    Skipped (None) when nltk is not importable. ``nltk.data.path`` is restored afterwards.
    """
    try:
        import nltk  # noqa: PLC0415
    except ImportError:
        return None
    saved = list(nltk.data.path)
    try:
        wn = load_wordnet(corpus_dir)
        cups = wn.synsets("cup")
        if not cups:
            return f"{corpus_dir}: synsets('cup') is empty"
        mugs = wn.synsets("mug", pos="n")
        sim = wn.wup_similarity(cups[0], mugs[0]) if mugs else None
        if sim is None:
            return f"{corpus_dir}: wup_similarity(cup, mug) gave nothing"
    except WordNetSetupError as exc:
        return str(exc)
    except Exception as exc:
        return f"{corpus_dir}: nltk failed on it: {type(exc).__name__}: {exc}"
    finally:
        nltk.data.path[:] = saved
    return None


# --------------------------------------------------------------------------------------------
# apt-get and nltk.download


def _privilege_prefix() -> list[str] | None:
    """``[]`` as root, ``sudo -n`` when that works without a password, else None."""
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        return []
    sudo = shutil.which("sudo")
    if sudo is None:
        return None
    try:
        ok = subprocess.run([sudo, "-n", "true"], capture_output=True, timeout=10).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return None
    return [sudo, "-n", "env", "DEBIAN_FRONTEND=noninteractive"] if ok else None


def _last_line(text: str) -> str:
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    return lines[-1] if lines else "no output"


def apt_install(packages: Iterable[str] = DEBIAN_PACKAGES) -> str | None:
    """``apt-get install -y`` the packages (``apt-get update`` once and retry on failure).

    Returns:
        None on success, else a one-line reason.
    """
    apt = shutil.which("apt-get")
    if apt is None:
        return "apt-get is not available"
    prefix = _privilege_prefix()
    if prefix is None:
        return "not root and `sudo -n` does not work, so apt-get cannot install"
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    install = [*prefix, apt, "install", "-y", "-q", "--no-install-recommends", *packages]

    def run(cmd: list[str]) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            cmd, capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL, timeout=_APT_TIMEOUT_S
        )

    try:
        result = run(install)
        if result.returncode != 0:
            # Usually "Unable to locate package": no package lists yet on a fresh machine.
            run([*prefix, apt, "update", "-q"])
            result = run(install)
    except (OSError, subprocess.SubprocessError) as exc:
        return f"apt-get failed: {exc}"
    if result.returncode != 0:
        return f"apt-get install failed: {_last_line(result.stderr or result.stdout)}"
    return None


def nltk_download(download_dir: str | Path, timeout_s: float = _DOWNLOAD_TIMEOUT_S) -> str | None:
    """``nltk.download('wordnet')`` into ``download_dir`` with a short socket timeout.

    Returns:
        None when nltk reports success, else a one-line reason.
    """
    try:
        import nltk  # noqa: PLC0415
    except ImportError:
        return "nltk is not installed, so it cannot download WordNet"
    import inspect  # noqa: PLC0415

    sink = io.StringIO()
    kwargs: dict = {"download_dir": str(download_dir), "quiet": True}
    try:
        if "print_error_to" in inspect.signature(nltk.download).parameters:
            kwargs["print_error_to"] = sink
    except (TypeError, ValueError):
        pass
    old_timeout = socket.getdefaulttimeout()
    saved_path = list(nltk.data.path)  # the downloader adds download_dir to it
    ok = False
    socket.setdefaulttimeout(timeout_s)
    try:
        Path(download_dir).mkdir(parents=True, exist_ok=True)
        with warnings.catch_warnings(), contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            warnings.simplefilter("ignore")
            ok = bool(nltk.download("wordnet", **kwargs))
    except Exception as exc:
        return f"nltk.download('wordnet') failed: {type(exc).__name__}: {exc}"
    finally:
        socket.setdefaulttimeout(old_timeout)
        if not ok:
            nltk.data.path[:] = saved_path
    if not ok:
        detail = " ".join(ln.removeprefix("[nltk_data]").strip() for ln in sink.getvalue().splitlines())
        return f"nltk.download('wordnet') failed: {detail or 'no detail'}"
    return None


# --------------------------------------------------------------------------------------------
# Putting it together


def default_target_root() -> Path:
    """Where to put a built or downloaded corpus: ``<sys.prefix>/nltk_data`` (on NLTK's path),
    or ``~/nltk_data`` when the prefix is not writable."""
    prefix_root = Path(sys.prefix) / "nltk_data"
    try:
        prefix_root.mkdir(parents=True, exist_ok=True)
        if os.access(prefix_root, os.W_OK):
            return prefix_root
    except OSError:
        pass
    return Path.home() / "nltk_data"


def ensure_wordnet(
    allow_apt: bool = True,
    allow_download: bool = True,
    *,
    search_paths: Iterable[str | Path] | None = None,
    debian_dir: str | Path = DEBIAN_DIR,
    target_root: str | Path | None = None,
) -> WordNetStatus:
    """Find WordNet, else build it from Debian's files (apt-installing them if allowed), else
    download it with nltk (if allowed). Never raises for a missing corpus: see ``status.ok``.

    Args:
        allow_apt: Try ``apt-get install wordnet-base wordnet-sense-index`` when Debian's files
            are absent (only as root or with passwordless sudo).
        allow_download: Try ``nltk.download('wordnet')`` as the last resort.
        search_paths: ``nltk_data`` roots to search first; NLTK's own by default.
        debian_dir: Where Debian's packages put WordNet.
        target_root: The ``nltk_data`` root to build or download into (default
            :func:`default_target_root`).
    """
    found = find_wordnet(search_paths)
    if found.ok:
        return found
    reasons: list[str] = []
    debian_dir = Path(debian_dir)

    problem = debian_problem(debian_dir)
    if problem and allow_apt:
        apt_error = apt_install()
        if apt_error:
            reasons.append(apt_error)
        problem = debian_problem(debian_dir)
    if problem:
        if not reasons:
            reasons.append(problem)
    else:
        root = Path(target_root) if target_root is not None else default_target_root()
        target = root / "corpora" / "wordnet"
        try:
            build_from_debian(debian_dir, target)
            bad = verify_corpus(target)
        except WordNetSetupError as exc:
            bad = str(exc)
        if bad is None:
            return WordNetStatus(True, str(target), "debian", f"WordNet built at {target} from {debian_dir}")
        reasons.append(bad)

    if allow_download:
        root = Path(target_root) if target_root is not None else default_target_root()
        dl_error = nltk_download(root)
        if dl_error is None:
            got = find_wordnet([root])
            if got.ok and got.path and Path(got.path).is_dir():
                bad = verify_corpus(got.path)
                if bad:
                    dl_error = bad
            if dl_error is None and got.ok:
                return WordNetStatus(True, got.path, "download", f"WordNet downloaded to {got.path}")
            dl_error = dl_error or got.message
        reasons.append(dl_error)

    return _missing("; ".join(reasons) if reasons else found.message)


def main(argv: list[str] | None = None) -> int:
    """Ensure WordNet and print one line; exit 1 for missing WordNet only when ``CI`` is true."""
    parser = argparse.ArgumentParser(prog="python -m coachbot.wordnet_setup", description=__doc__.splitlines()[0])
    parser.add_argument("--no-apt", action="store_true", help="do not try apt-get install")
    parser.add_argument("--no-download", action="store_true", help="do not try nltk.download")
    args = parser.parse_args(argv)
    status = ensure_wordnet(allow_apt=not args.no_apt, allow_download=not args.no_download)
    print(status.message, flush=True)
    if not status.ok and truthy(os.environ.get("CI")):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
