"""Run the test suite inside a real Blender:

    blender -b --factory-startup --python-exit-code 1 --python tests/run_in_blender.py -- [pytest args]

Blender's Python needs pytest and hypothesis; when they are missing this script borrows them from the
repository's .venv (made by tools/setup.sh) if its Python version matches Blender's. The conftest
notices it runs inside Blender and installs the extension into a temporary repository instead of
pointing Blender at a temporary user directory (a running Blender has already read its paths).
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _borrow_venv_packages() -> None:
    try:
        import hypothesis  # noqa: F401
        import pytest  # noqa: F401
    except ImportError:
        version = f"python{sys.version_info.major}.{sys.version_info.minor}"
        site = ROOT / ".venv" / "lib" / version / "site-packages"
        if not site.is_dir():
            raise SystemExit(f"pytest is not installed in Blender's Python and {site} does not exist: "
                             f"run tools/setup.sh or `{sys.executable} -m pip install pytest hypothesis`") from None
        sys.path.append(str(site))


def main() -> int:
    _borrow_venv_packages()
    import pytest

    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    if not any(Path(a.split("::")[0]).exists() for a in args if not a.startswith("-")):
        args.append(str(ROOT / "tests"))
    return pytest.main(["-c", str(ROOT / "pyproject.toml"), "--rootdir", str(ROOT), *args])


if __name__ == "__main__":
    code = main()
    if code:
        raise SystemExit(code)  # --python-exit-code 1 turns this into Blender's exit status
