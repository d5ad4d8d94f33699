"""The public header names every run-time parameter (one macro per entry): a C program reading the defaults
through the names finds the design's own values, computed here from the vehicle, not from the layout."""

import subprocess

import pytest

from quadsym.design.presets import preset
from quadsym.export.c_export import STRICT_FLAGS, generate_sources, render_sources
from quadsym.sim.closed_loop import LoopConfig

PROGRAM = r"""
#include <stdio.h>
#include "quadsym_controller.h"
int main(void) {
    quadsym_params_t p;
    quadsym_params_default(&p);
    printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", (double)p.outer[QUADSYM_OUTER_M],
           (double)p.outer[QUADSYM_OUTER_G], (double)p.outer[QUADSYM_OUTER_PERIOD],
           (double)p.outer[QUADSYM_OUTER_THRUST_MAX], (double)p.outer[QUADSYM_OUTER_LAM + 2],
           (double)p.inner[QUADSYM_INNER_ARM], (double)p.inner[QUADSYM_INNER_THRUST_FACTOR],
           (double)p.inner[QUADSYM_INNER_MASS], (double)p.inner[QUADSYM_INNER_OMEGA_MAX]);
    return QUADSYM_OUTER_MAX_DISTANCE + 1 == QUADSYM_N_OUTER_PARAMS && QUADSYM_INNER_DT + 1 == QUADSYM_N_INNER_PARAMS
           ? 0 : 3;
}
"""


@pytest.mark.parametrize("name, rate", [("ardrone2", 100.0), ("crazyflie", 250.0)])
def test_named_indices_read_the_designs_values(tmp_path, name, rate):
    design = preset(name)
    cfg = LoopConfig(design, "pid", rate=rate)
    generated, sizes = generate_sources(cfg, "double")
    for file_name, text in {**generated, **render_sources(cfg, "double", sizes), "main.c": PROGRAM}.items():
        (tmp_path / file_name).write_text(text)
    subprocess.run(["cc", "-O1", *STRICT_FLAGS, "main.c", "quadsym_controller.c", "quadsym_generated.c", "-lm", "-o",
                    "main"], cwd=tmp_path, check=True)
    done = subprocess.run(["./main"], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, "the last named index is not the vector's last entry"
    v = design.vehicle
    want = [v.mass, v.gravity, 1.0 / rate, 4 * v.thrust_factor * v.max_rotor_speed ** 2, design.axes["z"].lam,
            v.arm_length, v.thrust_factor, v.mass, v.max_rotor_speed]
    assert [float(x) for x in done.stdout.split()] == pytest.approx(want, rel=1e-15)
