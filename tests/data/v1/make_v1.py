import json, math, sys
import numpy as np
import coopdmp
from coopdmp import DiscreteDMP, PeriodicDMP, Formation, CooperativeTeam
out = sys.argv[1]
t = np.linspace(0.0, 1.0, 201)
u = t
mj = 10 * u**3 - 15 * u**4 + 6 * u**5
def demo(off):
    return np.column_stack([off + 0.5 * mj, -0.2 + 0.3 * mj + 0.1 * np.sin(np.pi * u) ** 3])
def fitted(reg, off):
    d = DiscreteDMP(2, 12, formulation="pastor2009")
    d.fit(t, demo(off), regression=reg)
    return d
ref = {}
d = fitted("lwpr", 0.1)
coopdmp.save(d, f"{out}/discrete_dmp_lwpr.json")
ref["discrete_dmp_lwpr"] = d.rollout(dt=0.001, n_steps=300).x.tolist()
tp = np.linspace(0, 2, 400)
p = PeriodicDMP(2, 15, omega=2 * math.pi)
p.fit(tp, np.column_stack([np.sin(2 * math.pi * tp), 0.3 * np.cos(4 * math.pi * tp)]))
p.amplitude = [1.2, 0.8]
coopdmp.save(p, f"{out}/periodic_dmp.json")
ref["periodic_dmp"] = p.rollout(dt=0.001, n_steps=300).x.tolist()
f = Formation.from_edges(3, 2, [(0, 1, 0.45, 1.0), (1, 2, 0.45, 1.0), (0, 2, 0.9, 0.5)])
coopdmp.save(f, f"{out}/formation.json")
team = CooperativeTeam([fitted("ridge", 0.0), fitted("lwr", 0.45), fitted("ridge", 0.9)], f, kappa=5.0, eta=2.0, alpha_err=1.0, scheme="rk4")
coopdmp.save(team, f"{out}/discrete_team.json")
ref["discrete_team"] = team.rollout(dt=0.001, n_steps=300).x.tolist()
pt = CooperativeTeam([p, p], Formation.from_edges(2, 2, [(0, 1, 0.2, 1.0)]), sync=0.5, phase_mode="shared")
coopdmp.save(pt, f"{out}/periodic_team.json")
ref["periodic_team"] = pt.rollout(dt=0.001, n_steps=300).x.tolist()
json.dump(ref, open(f"{out}/rollouts_x.json", "w"))
print(coopdmp.__version__)
