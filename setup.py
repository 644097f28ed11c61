"""Build of the compiled core (``passive_avoid._core._kernels``).

Everything else is declared in ``pyproject.toml``. The per-point equations are C headers in
``src/passive_avoid/_core``; one Cython module wraps the batch kernels. Flags:

* ``-O3``, no ``-march=native`` (the wheel must run on any machine of its architecture);
* ``-ffp-contract=off``: no fused multiply-add, so every formula is rounded exactly as
  written (the results do not depend on the CPU's FMA support);
* ``-fno-math-errno``: ``sqrt`` compiles to one instruction (errno is never read);
* OpenMP (``-fopenmp``, or ``-Xpreprocessor -fopenmp -lomp`` for Apple clang with libomp)
  for the multi-threaded batch path. A compiler without OpenMP builds a serial core (same
  results, one thread) and says so in a warning.
"""

from __future__ import annotations

import os
import sys
import tempfile
import warnings

from Cython.Build import cythonize
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

CORE = os.path.join("src", "passive_avoid", "_core")
HEADERS = sorted(os.path.join(CORE, name) for name in os.listdir(CORE) if name.endswith(".h"))

_PROBE = """
#include <omp.h>
int main(void) {
    int threads = 0;
    #pragma omp parallel reduction(+ : threads)
    threads += 1;
    return threads > 0 ? 0 : 1;
}
"""


def _openmp_flags(compiler) -> tuple[list[str], list[str]] | None:
    """(compile, link) flags with which ``compiler`` builds and links an OpenMP program."""
    if compiler.compiler_type == "msvc":
        return ["/openmp"], []
    candidates = [(["-fopenmp"], ["-fopenmp"])]
    if sys.platform == "darwin":
        candidates.append((["-Xpreprocessor", "-fopenmp"], ["-lomp"]))
    with tempfile.TemporaryDirectory() as scratch:
        source = os.path.join(scratch, "probe.c")
        with open(source, "w") as handle:
            handle.write(_PROBE)
        for compile_flags, link_flags in candidates:
            try:
                objects = compiler.compile([source], output_dir=scratch,
                                           extra_postargs=compile_flags)  # fmt: skip
                compiler.link_executable(objects, os.path.join(scratch, "probe"),
                                         extra_postargs=link_flags)  # fmt: skip
            except Exception:  # any failure means "no OpenMP this way"
                continue
            return compile_flags, link_flags
    return None


class BuildCore(build_ext):
    """``build_ext`` that adds the optimisation and OpenMP flags the compiler supports."""

    def build_extensions(self) -> None:
        if self.compiler.compiler_type == "msvc":
            base = ["/O2", "/fp:precise"]
        else:
            base = ["-O3", "-ffp-contract=off", "-fno-math-errno", "-std=c11"]
        openmp = _openmp_flags(self.compiler)
        if openmp is None:
            warnings.warn(
                "passive-avoid: the C compiler cannot build OpenMP programs; the compiled "
                "core is built serial (same results, one thread for large batches)",
                stacklevel=1,
            )
            compile_flags, link_flags = [], []
        else:
            compile_flags, link_flags = openmp
        for extension in self.extensions:
            extension.extra_compile_args = [*base, *compile_flags]
            extension.extra_link_args = [*link_flags]
        super().build_extensions()


extensions = [
    Extension(
        "passive_avoid._core._kernels",
        [os.path.join(CORE, "_kernels.pyx")],
        include_dirs=[CORE],
        depends=HEADERS,
    )
]

setup(
    ext_modules=cythonize(extensions, language_level=3, quiet=True),
    cmdclass={"build_ext": BuildCore},
)
