"""Noise-free accuracy of both estimators at emitters inside each robot's explicit region.

Two robots on a 40 m x 30 m map (the set-up of tests/test_localize_cli.py), 25 emitters drawn
uniformly inside each E_r (seed 0), noise-free logs (sigma 0), one lap.  Prints, per antenna,
robot and estimator, how many are found within 0.15 m, the median and the largest error
(inf = no successful fix).

    python benchmarks/bench_noise_free.py
"""
import math
import tempfile
from pathlib import Path

import numpy as np
import shapely
from geometry import Patrol, Sensing, map_from_polygons, coverage
from geometry.planfile import load_plan
from objectives import metrics
from planner.plan import Plan, write_plan
from studies.simulate import Emitter, SimOptions, simulate_log
from localize.logs import RssLog
from localize.pipeline import localize
W = (1, 1, 1, 1)
for antenna, patrols in [("omni",[Patrol("tri", (8, 10), 0.2, 8.0), Patrol("sq", (28, 18), 0.3, 6.0)]),("directional",[Patrol("tri", (10, 12), 0.4, 8.0), Patrol("sq", (28, 15), 0.1, 6.0)])]:
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]])
    s=Sensing.default(antenna)
    plan=Plan.from_patrols(world,s,W,metrics(patrols,world,s,W),patrols,seed=1)
    pf=load_plan(write_plan(plan,Path(tempfile.mkdtemp()) / "plan.yaml"))
    cov=coverage(list(pf.patrols),pf.sensing)
    rng=np.random.default_rng(0)
    for k,E in enumerate(cov.explicit):
        E=E.intersection(world.free)
        x0,y0,x1,y1=E.bounds; pts=[]
        while len(pts)<25:
            p=rng.uniform([x0,y0],[x1,y1])
            if E.contains(shapely.Point(*p)): pts.append(p)
        for est in ["paper","robust"]:
            errs=[]
            for p in pts:
                log=RssLog.from_columns(simulate_log(pf,Emitter(*p),SimOptions(noise_sigma_db=0),rng=1))
                e=localize(log,plan=pf,estimator=est).estimate
                errs.append(math.hypot(e.x-p[0],e.y-p[1]) if e.success else float('inf'))
            errs=np.array(errs); print(antenna,k,est,'within0.15: %d/25'%(errs<=0.15).sum(),'max %.2f'%errs.max(), 'median %.3f'%np.median(errs))
