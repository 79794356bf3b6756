"""The module imports and solves with no display and no network, and pulls in no plotting."""
import os
import subprocess
import sys

SCRIPT = r"""
import socket, sys

def no_network(*args, **kwargs):
    raise OSError("network access during import")

socket.socket = no_network
socket.create_connection = no_network
socket.getaddrinfo = no_network

import multiphase as mp
summary, solution = mp.HybridIlqr(mp.make_integrator("euler")).solve(
    mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=0.1)))
assert summary.is_solution_usable(), summary.brief_report()
assert "matplotlib" not in sys.modules
print("ok", solution.cost())
"""


def test_import_without_display_or_network():
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MPLBACKEND", "http_proxy", "https_proxy")
    }
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("ok ")
