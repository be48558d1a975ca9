"""Runs inside Yade (`yade -n -x yade_script.py CASES.json OUT.json`), not in the venv.

Each case: a sphere with its rotations blocked (a point mass) hits a wall with
Yade's ViscElMat (Law2_ScGeom_ViscElPhys_Basic), given k_n, k_t, eta_n, eta_t, the
friction angle, the incoming velocity and the time step. Writes the take-off ratios.
Yade combines the two bodies' constants in series, so each material gets twice the
contact's value.
"""

import json
import math
import sys

from yade import O, utils
from yade.wrapper import (Bo1_Sphere_Aabb, Bo1_Wall_Aabb, ForceResetter, Ig2_Wall_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                          Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_ViscElPhys_Basic, NewtonIntegrator, ViscElMat)

RADIUS = 0.01


def run(case):
    O.reset()
    mat = O.materials.append(ViscElMat(kn=2 * case["k_n"], ks=2 * case["k_t"], cn=2 * case["eta_n"], cs=2 * case["eta_t"],
                                       frictionAngle=case["phi"], density=1.0))
    sphere = utils.sphere((0, 0, RADIUS), RADIUS, material=mat)
    sphere.state.mass = case["m"]
    sphere.state.blockedDOFs = "XYZ"
    sphere.state.vel = (case["v1"], 0, case["v3"])
    O.bodies.append([utils.wall(0, axis=2, sense=1, material=mat), sphere])
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
                 InteractionLoop([Ig2_Wall_Sphere_ScGeom()], [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()]),
                 NewtonIntegrator(damping=0, gravity=(0, 0, 0))]
    O.dt = case["dt"]
    steps, touched = 0, False
    while steps < 10_000_000:
        O.step()
        steps += 1
        touched = touched or sphere.state.pos[2] < RADIUS
        if touched and sphere.state.pos[2] > RADIUS and not any(i.isReal for i in O.interactions):
            break
    v = sphere.state.vel
    return {"R_en": v[2] / -case["v3"], "R_et": v[0] / case["v1"], "steps": steps}


cases = json.load(open(sys.argv[1]))
json.dump([run(c) for c in cases], open(sys.argv[2], "w"))
