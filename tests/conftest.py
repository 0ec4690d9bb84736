import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tools import repo_package  # noqa: E402

repo_package.load()
