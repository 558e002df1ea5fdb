# The web app's server module imports Starlette (the 'app' extra): without it, its doctests are not
# collected (tests/test_app*.py then skip, and in CI, which installs the extra, a skip fails).
import importlib.util

collect_ignore = [] if importlib.util.find_spec("starlette") else ["src/anisorotor/app/server.py"]
