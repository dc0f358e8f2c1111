import sys
from pathlib import Path

# The suite runs from a checkout without installing the package.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
