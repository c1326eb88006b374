"""The optional C++ extension of the batched engine's Pinocchio pass (everything else is in pyproject.toml).

``ffsr_pin.model._pinocchio_pass`` is compiled against the headers and libraries of the ``pin`` and
``cmeel-eigen`` wheels found in the build environment (pyproject's ``build-system.requires``). It is optional: with
no C++ compiler, or no headers, the install goes on without it and the engine takes its Python loop (see
ffsr_pin/model/pinocchio_pass.py, and ``ffsr info``). ``FFSR_PIN_BUILD_EXTENSION=0`` skips the build.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from setuptools import Extension, setup

SOURCE = "ffsr_pin/model/_pinocchio_pass.cpp"

# Pinocchio's CMake targets (lib/cmake/pinocchio/pinocchioTargets.cmake) give these to every user of its headers:
# the extern declarations of libpinocchio_default's instantiations, and boost.mpl's and boost.fusion's sizes.
DEFINITIONS = [
    ("PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", None),
    ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
    ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
    ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
    ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
]


def cmeel_prefixes() -> list[Path]:
    """The ``cmeel.prefix`` folders on sys.path (each holds include/ and lib/ of the cmeel wheels installed there)."""
    found = [Path(entry) / "cmeel.prefix" for entry in sys.path if entry]
    return list(dict.fromkeys(prefix for prefix in found if prefix.is_dir()))


def cxx11_abi(library: Path) -> int:
    """1 when the library's C++ names use libstdc++'s C++11 string ABI (``std::__cxx11::basic_string``, mangled
    ``St7__cxx11``), else 0: a std::string of the other ABI has another size, and so would Pinocchio's Model here."""
    return int(b"St7__cxx11" in library.read_bytes())


def extensions() -> list[Extension]:
    if os.environ.get("FFSR_PIN_BUILD_EXTENSION", "").strip() == "0":
        print("ffsr_pin: FFSR_PIN_BUILD_EXTENSION=0, the Pinocchio pass stays Python", file=sys.stderr)
        return []
    prefixes = cmeel_prefixes()
    pinocchio = [p for p in prefixes if (p / "include" / "pinocchio" / "config.hpp").is_file()]
    eigen = [p / "include" / "eigen3" for p in prefixes if (p / "include" / "eigen3" / "Eigen" / "Core").is_file()]
    if not pinocchio or not eigen:
        missing = "pin" if not pinocchio else "cmeel-eigen"
        print(
            f"ffsr_pin: no {missing} headers in the build environment, the Pinocchio pass stays Python", file=sys.stderr
        )
        return []
    prefix = pinocchio[0]
    abi = ("_GLIBCXX_USE_CXX11_ABI", str(cxx11_abi(prefix / "lib" / "libpinocchio_default.so")))
    python_version = f"{sys.version_info.major}{sys.version_info.minor}"
    return [
        Extension(
            "ffsr_pin.model._pinocchio_pass",
            [SOURCE],
            include_dirs=[str(prefix / "include"), str(eigen[0])],
            define_macros=[*DEFINITIONS, abi],
            library_dirs=[str(prefix / "lib")],
            # no rpath: `import pinocchio` (which pinocchio_pass.py does first) has loaded both by their sonames
            libraries=["pinocchio_default", f"boost_python{python_version}"],
            extra_compile_args=["-std=c++17", "-O2", "-g0", "-Wno-deprecated-declarations"],
            language="c++",
            optional=True,
        )
    ]


setup(ext_modules=extensions())
