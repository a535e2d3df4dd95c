"""Where the jinja2 templates live, and the environment that renders code from them.

The templates have one home, the repository's top-level ``templates/`` folder (one folder
per backend, and ``latex/``).  An installed wheel ships it as the package
``symdyn.templates`` (``pyproject.toml`` maps that package to the folder).  Code imported
from a source tree (a checkout with ``pyproject.toml`` beside ``symdyn/``, installed in
editable mode or not) uses that tree's own ``templates/``.
"""
from __future__ import annotations

import os
import tempfile
from functools import lru_cache
from importlib import resources
from pathlib import Path

import jinja2
from jinja2.bccache import Bucket, BytecodeCache

from ..errors import SymdynError
from ..runtime.compiler import cache_root
from . import trigonometry_kernel


@lru_cache(maxsize=1)
def templates_folder() -> Path:
    """The folder holding the templates (``<source tree>/templates`` or ``symdyn.templates``)."""
    tree = Path(__file__).resolve().parents[2]
    if (tree / "pyproject.toml").is_file() and (tree / "templates" / "c").is_dir():
        folder = tree / "templates"
    else:
        try:
            folder = Path(str(resources.files("symdyn.templates")))
        except ModuleNotFoundError:
            folder = tree / "templates"
    if not (folder / "c").is_dir():
        raise SymdynError(f"the code templates are missing (looked in {folder}); "
                          "reinstall symdyn")
    return folder


#: The code environment's options; its compiled templates are cached under a name made
#: of them and of jinja2's version (:class:`CompiledTemplates`).
_OPTIONS = {"trim_blocks": True, "lstrip_blocks": True, "keep_trailing_newline": True,
            "autoescape": False}


class CompiledTemplates(BytecodeCache):
    """jinja2's compiled form of each code template, kept in ``folder`` between processes
    (as Python keeps ``.pyc`` files): a fresh interpreter's first emission then loads the
    templates instead of compiling them (measured on the Puma 560: about 0.2 CPU s of its
    3).  An entry is used only for the template source it was compiled from (jinja2 keeps
    the source's checksum in it) and, by its file name, the same jinja2 version and
    environment options; the folder is made on first use, an entry is written whole by a
    rename, and a folder that cannot be written only leaves the templates compiled anew
    each time."""

    def __init__(self, folder: Path):
        self.folder = folder
        tag = "-".join(f"{key}{int(value)}" for key, value in sorted(_OPTIONS.items()))
        self.stem = f"code-{jinja2.__version__}-{tag}-"

    def _file(self, bucket: Bucket) -> Path:
        return self.folder / f"{self.stem}{bucket.key}.cache"

    def load_bytecode(self, bucket: Bucket) -> None:
        try:
            with open(self._file(bucket), "rb") as stream:
                bucket.load_bytecode(stream)
        except (OSError, EOFError, ValueError, TypeError):
            bucket.reset()

    def dump_bytecode(self, bucket: Bucket) -> None:
        target = self._file(bucket)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            descriptor, staged = tempfile.mkstemp(dir=self.folder, prefix=target.name,
                                                  suffix=".tmp")
            try:
                with os.fdopen(descriptor, "wb") as stream:
                    bucket.write_bytecode(stream)
                os.replace(staged, target)
            finally:
                if os.path.exists(staged):
                    os.remove(staged)
        except OSError:
            pass


@lru_cache(maxsize=1)
def code_environment() -> jinja2.Environment:
    """The cached jinja2 environment of the code templates, their compiled form kept in
    ``<cache root>/templates`` (:class:`CompiledTemplates`).  Its one global,
    ``trigonometry``, holds the literals of the polynomial sin and cos
    (:data:`symdyn.codegen.trigonometry_kernel.TEMPLATE_VALUES`), which every language's
    template prints."""
    environment = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_folder())),
        undefined=jinja2.StrictUndefined,
        bytecode_cache=CompiledTemplates(cache_root() / "templates"), **_OPTIONS)
    environment.globals["trigonometry"] = trigonometry_kernel.TEMPLATE_VALUES
    return environment
