"""Compiling a LaTeX document to PDF with pdflatex (or latexmk)."""
from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from ..errors import SymdynError
from ..files import write_atomic


def compile_pdf(tex_path, engine: str | None = None, timeout: float = 300) -> Path:
    """Run pdflatex (or latexmk) on ``tex_path``; the PDF is written beside it.

    Raises
    ------
    SymdynError
        If no LaTeX engine is installed, or compilation fails (with the log's errors).
    """
    tex_path = Path(tex_path).resolve()
    engine = engine or ("pdflatex" if shutil.which("pdflatex") else
                        "latexmk" if shutil.which("latexmk") else None)
    if engine is None or shutil.which(engine) is None:
        raise SymdynError("--pdf needs pdflatex or latexmk (Debian: apt-get install "
                          "texlive-latex-base texlive-latex-recommended)")
    with tempfile.TemporaryDirectory(prefix="symdyn-latex-") as folder:
        command = ([engine, "-pdf", "-interaction=nonstopmode", "-halt-on-error",
                    f"-output-directory={folder}", str(tex_path)] if engine.endswith("latexmk")
                   else [engine, "-interaction=nonstopmode", "-halt-on-error",
                         f"-output-directory={folder}", str(tex_path)])
        # in the document's folder, so that its \includegraphics names resolve
        result = subprocess.run(command, capture_output=True, text=True, timeout=timeout,
                                cwd=tex_path.parent)
        log_path = Path(folder) / (tex_path.stem + ".log")
        log_text = log_path.read_text(errors="replace") if log_path.exists() else result.stdout
        pdf = Path(folder) / (tex_path.stem + ".pdf")
        if result.returncode != 0 or not pdf.exists():
            errors = [line for line in log_text.splitlines() if line.startswith("!")]
            raise SymdynError(f"{engine} failed on {tex_path}: "
                              f"{'; '.join(errors[:5]) or result.stdout[-500:]}")
        target = tex_path.with_suffix(".pdf")
        write_atomic(target, pdf.read_bytes())
        write_atomic(tex_path.with_suffix(".log"), log_text)
    return target
