"""SIGTERM to another solver that carries the fibres as a function object (issue 25: "the
stop handling must work"; the function object had none, so pimpleFoam died by the
default action of the signal wherever it was, with no fibre state since the last write).

Now the function object replaces the solver's handlers by the flag (fiberStop.H): at the
end of the step in progress it writes that step completely (flow fields and fibres), the
solver ends its loop after it and exits with 143 and one stop line naming that time as
the last complete one, which restarts like any written time. Reference: the written
time itself (its state dictionary, the last one written, and the flow fields) and
``read_state``; the restart must go on to the end time.
"""

from __future__ import annotations

import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
from test_function_object import DUCT_SETS, FIBRES, _duct, _functions

from foamfiber._results import read_state, written_times

from cloudcase import set_control, write_cloud_properties

pytestmark = pytest.mark.solver

STOP = re.compile(
    r"pimpleFoam: stopped by SIGTERM at time (\S+); last complete time (\S+) "
    r"\(the solver ends after this time step\)\n"
)


def _pimple_then_sigterm(case: Path, env: dict[str, str], after: str) -> tuple[int, str]:
    log = case / "log.pimpleFoam"
    with log.open("w") as out:
        proc = subprocess.Popen(["pimpleFoam", "-case", str(case)], env=env, stdout=out,
                                stderr=subprocess.STDOUT)
        try:
            deadline = time.monotonic() + 120
            while after not in log.read_text():
                assert time.monotonic() < deadline and proc.poll() is None, log.read_text()
                time.sleep(0.02)
            proc.send_signal(signal.SIGTERM)
            code = proc.wait(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    return code, log.read_text()


def test_sigterm_to_pimplefoam_with_fibres_writes_the_step_and_stops(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    case = _duct(tmp_path / "case", foam_env, endTime="0.3", writeInterval="1000")
    write_cloud_properties(case, flow="type interpolated;", sets=DUCT_SETS,
                           time_step="type responseTime; factor 0.5;",
                           extra="wallInteraction remove;")
    _functions(case, FIBRES)
    code, log = _pimple_then_sigterm(case, foam_env, "\nTime = 0.05\n")
    assert code == 143, (code, log[-3000:])
    m = STOP.search(log)
    assert m, log[-3000:]
    stopped = m.group(1)
    assert m.group(2) == stopped
    assert 0.05 <= float(stopped) < 0.3
    # the stopped time is written whole: flow fields and a complete fibre state
    assert written_times(case) == [stopped]
    for field in ("U", "p", "phi"):
        assert (case / stopped / field).is_file(), field
    state = read_state(case, stopped)
    assert state["initial"].n_fibers + state["initial"].n_removed \
        + state["initial"].n_escaped == 5
    # and it restarts from there to the end time
    set_control(case, startFrom="latestTime", writeInterval="20")
    proc = subprocess.run(["pimpleFoam", "-case", str(case)], env=foam_env,
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert written_times(case)[-1] == "0.3"
