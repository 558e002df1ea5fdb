import sys

from anisorotor.cli import console

sys.exit(console())
