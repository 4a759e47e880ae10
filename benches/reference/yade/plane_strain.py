# -*- coding: utf-8 -*-
"""
YADE reference scene: plane-strain angle-of-repose (AOR) test with 4-sphere tetrahedral clumps
(after Duverger et al., Granular Matter 2024, JGS round-robin benchmark; the device is
described in docs/physics.md#plane-strain-device, the grain in docs/physics.md#the-grain).

Run headless:   yade -j1 -n -x plane_strain.py
All parameters come from environment variables (see PARAMS below), e.g.
    N=300 SEED=1 MODE=instant OUT=res.json yade -j1 -n -x plane_strain.py

Writes one JSON line to $OUT (and to stdout, prefixed with 'RESULT ').
"""
import os, sys, time, json, math, random
import numpy as np
from yade import *
from yade import pack, utils
import yade


def env(name, default, typ=float):
    v = os.environ.get(name)
    return typ(v) if v not in (None, "") else default


# ----------------------------------------------------------------------------- parameters
N = env("N", 2150, int)                   # number of clumps
SEED = env("SEED", 1, int)
RHO = env("RHO", 10000.0)                 # kg/m3 (paper: 1111; 10000 allowed, AOR independent of rho)
MODE = os.environ.get("MODE", "instant")  # 'instant' (gate erased) or 'lift' (gate lifted at VLIFT)
VLIFT = env("VLIFT", 4.3e-2)              # m/s
KN = env("KN", 58250.0)                   # N/m, contact normal stiffness
KS_KN = env("KS_KN", 0.37)
EN = env("EN", 0.8)                       # normal restitution (viscous dashpot, docs/physics.md#contact-law)
PHI_PP = env("PHI_PP", 35.5)              # deg, particle/particle friction angle
PHI_PW = env("PHI_PW", 27.2)              # deg, particle/wall friction angle
GRAV = env("GRAV", 9.81)
DAMP_GEN = env("DAMP_GEN", 0.2)           # Cundall local damping during deposition only (docs/physics.md#generation)
DT_FACTOR = env("DT_FACTOR", 0.5)         # dt = DT_FACTOR*sqrt(m_sphere/Kn) (docs/physics.md#time-step)
SCALE = env("SCALE", (N / 2150.0) ** (1.0 / 3.0))  # box length scale w.r.t. the full test
L = env("L", 0.10 * SCALE)                # container length along x (gate at x=L)
DEPTH = env("DEPTH", 0.10 * SCALE)        # plane-strain depth along y (10 cm for N=2150: docs/physics.md#plane-strain-device)
H = env("H", 0.19 * SCALE)                # nominal container height
RIDGE = env("RIDGE", 0.005)               # fixed ridge height at the bottom of the gate side
GEN_FRAC = env("GEN_FRAC", 0.18)          # solid fraction of circumscribed spheres in the initial cloud
CHECK = env("CHECK", 500, int)            # steps between state checks (docs/physics.md#stopping-rules)
KE_TOL = env("KE_TOL", 1e-6)              # collapse stop: KE/KEmax < KE_TOL ...
UNB_TOL = env("UNB_TOL", 0.01)            # ... or unbalanced force < UNB_TOL (after T_MIN)
GEN_KE_TOL = env("GEN_KE_TOL", 1e-6)      # deposition stop: KE/KEmax < GEN_KE_TOL or unbalanced < UNB_TOL
UNB_KE_TOL = env("UNB_KE_TOL", 1e-4)      # the collapse's unbalanced-force stop also needs KE/KEmax < UNB_KE_TOL
T_MIN = env("T_MIN", 0.5)                 # s, min. collapse time before testing the stop criteria
T_MAX = env("T_MAX", 0.0)                 # s, max. collapse time (0: auto)
MAX_WALL = env("MAX_WALL", 1500.0)        # s, wall-clock limit of the collapse phase (then extrapolate)
LOST_MARGIN = env("LOST_MARGIN", 0.01)  # clumps with centre x > L + LOST_MARGIN (or below the floor) are deleted (docs/physics.md#lost-grains)
BENCH_STEPS = env("BENCH_STEPS", 2000, int)  # timed steps on the static deposited sample (gate closed)
OUT = os.environ.get("OUT", "")
DUMP = os.environ.get("DUMP", "")         # optional: file for final sphere positions (x y z clumpId)
SAMPLE = os.environ.get("SAMPLE", "")     # optional: the settled sample as an aor-campaign state file (`aor-campaign measure --kind initial`)
SAMPLE_ONLY = env("SAMPLE_ONLY", 0, int)  # 1: stop once the sample is written

R_CIRC = 5e-3                              # clump circumscribed radius
R_S = 3.101e-3                             # member sphere radius
A_OFF = R_CIRC - R_S                       # centre-to-member distance (1.899 mm)
V_CLUMP = 3.3304e-7                        # clump volume (overlaps counted once), m3
I_OVER_RHO = 2.584e-12                     # isotropic inertia / rho, m5
D_CLUMP = 2 * R_CIRC                       # 1 cm, AOR bin size

random.seed(SEED)
np.random.seed(SEED)

# ----------------------------------------------------------------------------- materials (docs/physics.md#contact-properties)
m_clump = RHO * V_CLUMP
I_clump = RHO * I_OVER_RHO
m_sphere = RHO * 4.0 / 3.0 * math.pi * R_S ** 3
KS = KS_KN * KN
lnE = math.log(EN)
zeta = -lnE / math.sqrt(math.pi ** 2 + lnE ** 2)
# Contact damping coefficients from e_n with the CLUMP mass (YADE would otherwise use the member-sphere mass),
# the damping-ratio recipe of docs/physics.md#damping-recipes:
cn_pp = 2 * zeta * math.sqrt(KN * m_clump / 2.0)   # clump-clump: reduced mass m/2
cn_pw = 2 * zeta * math.sqrt(KN * m_clump)         # clump-wall: reduced mass m
# Ip2_ViscElMat_ViscElMat_ViscElPhys combines material values in series: x = 1/(1/x1+1/x2).
kn_mat = 2 * KN
ks_mat = 2 * KS
cn_p = 2 * cn_pp
cn_w = 1.0 / (1.0 / cn_pw - 1.0 / cn_p)
pMat = O.materials.append(ViscElMat(kn=kn_mat, ks=ks_mat, cn=cn_p, cs=0.0, density=RHO,
                                    frictionAngle=math.radians(PHI_PP), label="particles"))
wMat = O.materials.append(ViscElMat(kn=kn_mat, ks=ks_mat, cn=cn_w, cs=0.0, density=RHO,
                                    frictionAngle=math.radians(PHI_PW), label="walls"))
# friction: Ip2 takes min(frictionAngle1, frictionAngle2) -> pp 35.5, pw 27.2 deg.

DT = DT_FACTOR * math.sqrt(m_sphere / KN)
O.dt = DT

# ----------------------------------------------------------------------------- initial cloud
# Non-overlapping cloud of circumscribed spheres (R=5 mm) in a tall box, then each is replaced
# by a randomly oriented clump (so clumps do not overlap).
vol_needed = N * 4.0 / 3.0 * math.pi * R_CIRC ** 3 / GEN_FRAC
zgen = vol_needed / (L * DEPTH)
sp = pack.SpherePack()
for attempt in range(10):
    sp = pack.SpherePack()
    nplaced = sp.makeCloud((R_CIRC * 1.001, R_CIRC * 1.001, R_CIRC * 1.001),
                           (L - R_CIRC * 1.001, DEPTH - R_CIRC * 1.001, zgen), rMean=R_CIRC, rRelFuzz=0.0,
                           num=N, periodic=False, seed=SEED + 1000 * attempt)
    if nplaced >= N:
        break
    zgen *= 1.15
assert len(sp) >= N, "could not place %d clumps (placed %d)" % (N, len(sp))
centres = [c for c, r in sp][:N]
zTop = max(c[2] for c in centres) + R_CIRC

tet = [Vector3(1, 1, 1), Vector3(1, -1, -1), Vector3(-1, 1, -1), Vector3(-1, -1, 1)]
tet = [v * (A_OFF / math.sqrt(3.0)) for v in tet]


def random_quat():
    u1, u2, u3 = random.random(), random.random(), random.random()
    q = Quaternion(math.sqrt(1 - u1) * math.sin(2 * math.pi * u2), math.sqrt(1 - u1) * math.cos(2 * math.pi * u2),
                   math.sqrt(u1) * math.sin(2 * math.pi * u3), math.sqrt(u1) * math.cos(2 * math.pi * u3))
    q.normalize()
    return q


clumpIds = []
for c in centres:
    q = random_quat()
    members = [sphere(Vector3(c) + q * v, R_S, material=pMat) for v in tet]
    cid, mids = O.bodies.appendClumped(members, discretization=0)
    b = O.bodies[cid]
    b.state.mass = m_clump                              # exact values from the paper
    b.state.inertia = Vector3(I_clump, I_clump, I_clump)
    clumpIds.append(cid)
n_spheres = 4 * len(clumpIds)

# ----------------------------------------------------------------------------- walls (boxes, docs/physics.md#walls)
t = 0.005                       # wall half-thickness
Hwall = max(zTop, H) + 0.02
def wall(x0, x1, y0, y1, z0, z1):
    return O.bodies.append(box(center=((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2),
                               extents=((x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2),
                               fixed=True, material=wMat, wire=True))
floor = wall(-2 * t, L + env("GATE_T", 0.002), -2 * t, DEPTH + 2 * t, -2 * t, 0.0)
back = wall(-2 * t, 0.0, -2 * t, DEPTH + 2 * t, 0.0, Hwall)
front_y0 = wall(-2 * t, L + 2 * t, -2 * t, 0.0, 0.0, Hwall)
front_y1 = wall(-2 * t, L + 2 * t, DEPTH, DEPTH + 2 * t, 0.0, Hwall)
tg = env("GATE_T", 0.002)      # ridge / gate plate thickness
ridge = wall(L, L + tg, 0.0, DEPTH, 0.0, RIDGE)
gate = wall(L, L + tg, 0.0, DEPTH, RIDGE, Hwall)

# ----------------------------------------------------------------------------- engines
newton = NewtonIntegrator(damping=DAMP_GEN, gravity=(0, 0, -GRAV), label="newton")
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
        [Ip2_ViscElMat_ViscElMat_ViscElPhys()],
        [Law2_ScGeom_ViscElPhys_Basic()],
    ),
    newton,
    TranslationEngine(ids=[gate], velocity=0.0, translationAxis=(0, 0, 1), dead=True, label="lifter"),
    PyRunner(command="check()", iterPeriod=CHECK, label="checker"),
]

alive = set(clumpIds)
state = {"phase": "gen", "kemax": 0.0, "lost": 0, "stop": "", "t0": 0.0, "it0": 0, "tsim0": 0.0,
         "ke": 0.0, "unb": 1.0}


def kinetic_energy():
    """KE of clumps still inside the container (x <= L + R_CIRC); falling escapees are excluded."""
    ke = 0.0
    for cid in alive:
        s = O.bodies[cid].state
        if s.pos[0] <= L + R_CIRC:
            ke += 0.5 * s.mass * s.vel.squaredNorm() + 0.5 * I_clump * s.angVel.squaredNorm()
    return ke


def remove_lost():
    gone = []
    for cid in alive:
        p = O.bodies[cid].state.pos
        if p[0] > L + LOST_MARGIN or p[2] < -0.02 or p[0] < -0.05 or p[1] < -0.05 or p[1] > DEPTH + 0.05:
            gone.append(cid)
    for cid in gone:
        O.bodies.erase(cid, True)
        alive.discard(cid)
    state["lost"] += len(gone)


def gate_bottom():
    return O.bodies[gate].state.pos[2] - (Hwall - RIDGE) / 2


def check():
    ke = kinetic_energy()
    state["kemax"] = max(state["kemax"], ke)
    unb = utils.unbalancedForce()
    state["ke"], state["unb"] = ke, unb
    tph = O.time - state["tsim0"]
    if state["phase"] == "gen":
        # deposition: wait until clumps have fallen (KE peak passed), then static
        if tph > 0.1 and ke < GEN_KE_TOL * state["kemax"]:
            state["stop"] = "gen_ke"
            O.pause()
        elif tph > 0.3 and unb < UNB_TOL and ke < 1e-3 * state["kemax"]:
            state["stop"] = "gen_unb"
            O.pause()
    else:
        remove_lost()
        if tph > T_MIN and ke < KE_TOL * state["kemax"]:
            state["stop"] = "ke_ratio"
            O.pause()
        elif tph > T_MIN and unb < UNB_TOL and ke < UNB_KE_TOL * state["kemax"] and (MODE != "lift" or gate_bottom() > fill_height):
            state["stop"] = "unbalanced"
            O.pause()
        elif tph > T_MAX_EFF:
            state["stop"] = "t_max"
            O.pause()
        elif time.time() - state["t0"] > MAX_WALL:
            state["stop"] = "wall_limit"
            O.pause()
    if os.environ.get("VERBOSE"):
        print("it=%d t=%.4f phase=%s ke=%.3e kemax=%.3e unb=%.3e alive=%d" % (
            O.iter, O.time, state["phase"], ke, state["kemax"], unb, len(alive)), flush=True)


def run_until_paused():
    """O.run() then wait with time.sleep (releases the GIL, no CPU use). NB: O.wait() in YADE 2023.02a
    keeps the main thread busy at ~100% of a core, which halves the speed on a 2-core box and makes -j2 crawl."""
    O.run()
    while O.running:
        time.sleep(0.02)


# ----------------------------------------------------------------------------- run: deposition
T_MAX_EFF = T_MAX if T_MAX > 0 else (3.0 if MODE == "instant" else Hwall / VLIFT + 3.0)
t0 = time.time()
state["t0"] = t0
run_until_paused()
wall_gen = time.time() - t0
it_gen = O.iter
print("deposition done: it=%d t=%.3f s wall=%.1f s stop=%s" % (it_gen, O.time, wall_gen, state["stop"]), flush=True)
gen_stop = state["stop"]

# sample state after deposition
zs_after_gen = [O.bodies[cid].state.pos[2] for cid in alive]
fill_height = max(zs_after_gen) + R_CIRC


def write_sample(path):
    """The settled sample in aor-campaign's state-file format: grains with their member spheres, no contacts."""
    bodies = []
    for k, cid in enumerate(sorted(alive)):
        c = O.bodies[cid]
        spheres = [dict(center=list(O.bodies[m].state.pos), radius=R_S) for m in sorted(c.shape.members.keys())]
        bodies.append(dict(id=k, center=list(c.state.pos), mass=m_clump, volume=V_CLUMP, spheres=spheres))
    snapshot = dict(device=dict(kind="plane-strain", l_par=L, w_par=DEPTH, h_par=H, ridge_height=RIDGE),
                    gravity=[0.0, 0.0, -GRAV], grain_diameter=D_CLUMP, bodies=bodies, contacts=[])
    with open(path, "w") as f:
        json.dump(snapshot, f)
    print("sample written to %s (%d clumps)" % (path, len(bodies)), flush=True)


if SAMPLE:
    write_sample(SAMPLE)
    if SAMPLE_ONLY:
        sys.exit(0)

# ----------------------------------------------------------------------------- speed benchmark on the static sample
checker.dead = True
tb = time.time()
if BENCH_STEPS > 0:              # (O.run(0) would run forever)
    O.run(BENCH_STEPS, False)
    while O.running:
        time.sleep(0.02)
wall_bench = time.time() - tb
ips_bench = BENCH_STEPS / wall_bench if BENCH_STEPS > 0 else float("nan")
checker.dead = False
n_int_bench = sum(1 for i in O.interactions if i.isReal)
loadavg_bench = os.getloadavg()[0]   # 1-min load average right after the timed steps (machine may be shared)
print("static-sample benchmark: %d steps in %.2f s -> %.1f it/s (%d real interactions)" % (BENCH_STEPS, wall_bench, ips_bench, n_int_bench), flush=True)

# ----------------------------------------------------------------------------- run: collapse
newton.damping = 0.0
state.update(phase="collapse", kemax=0.0, stop="", tsim0=O.time)
if MODE == "instant":
    O.bodies.erase(gate)
else:
    lifter.velocity = VLIFT
    lifter.dead = False
t1 = time.time()
state["t0"] = t1
it1 = O.iter
run_until_paused()
wall_col = time.time() - t1
it_col = O.iter - it1
remove_lost()
print("collapse done: it=%d t=%.3f s wall=%.1f s stop=%s" % (it_col, O.time - state["tsim0"], wall_col, state["stop"]), flush=True)

# ----------------------------------------------------------------------------- AOR (paper's method, docs/physics.md#angle-of-repose)
pts = []  # member sphere centres
for cid in alive:
    for mid in O.bodies[cid].shape.members.keys():
        p = O.bodies[mid].state.pos
        pts.append((p[0], p[1], p[2], cid))
pts = np.array(pts)
nx = max(1, int(round(L / D_CLUMP)) - 1)
ny = max(1, int(round(DEPTH / D_CLUMP)) - 1)
top = {}
for x, y, z, cid in pts:
    if not (0 <= x <= L and 0 <= y <= DEPTH):
        continue
    i = min(int(x / (L / nx)), nx - 1)
    j = min(int(y / (DEPTH / ny)), ny - 1)
    if (i, j) not in top or z > top[(i, j)][1]:
        top[(i, j)] = (x, z)
surf = np.array(list(top.values()))
xt = L - surf[:, 0]
zz = surf[:, 1]
keep = (xt >= 0.32 * D_CLUMP) & (xt <= L)
xt, zz = xt[keep], zz[keep]
npts = len(xt)
if npts >= 3:
    a1, b1 = np.polyfit(xt, zz, 1)
    res = zz - (a1 * xt + b1)
    std_a1 = math.sqrt((res ** 2).sum() / (npts - 2) / ((xt - xt.mean()) ** 2).sum())
    aor = math.degrees(math.atan(abs(a1)))
    aor_std = math.degrees(std_a1 / (1 + a1 ** 2))
else:
    a1 = b1 = aor = aor_std = float("nan")

# ----------------------------------------------------------------------------- coordination number (docs/physics.md#coordination-number)
pairs = set()
n_pw = 0
for i in O.interactions:
    if not i.isReal:
        continue
    b1_, b2_ = O.bodies[i.id1], O.bodies[i.id2]
    if b1_.isClumpMember and b2_.isClumpMember:
        c1, c2 = b1_.clumpId, b2_.clumpId
        pairs.add((min(c1, c2), max(c1, c2)))
    else:
        n_pw += 1
n_alive = len(alive)
Z = 2.0 * len(pairs) / n_alive if n_alive else float("nan")

if DUMP:
    np.savetxt(DUMP, pts, header="x y z clumpId (member sphere centres, r=%g)" % R_S)

ips_col = it_col / wall_col if wall_col > 0 else float("nan")
ips_gen = it_gen / wall_gen if wall_gen > 0 else float("nan")
ips_all = (it_gen + it_col) / (wall_gen + wall_col)
result = dict(
    n_clumps=N, n_spheres=n_spheres, seed=SEED, rho=RHO, mode=MODE, v_lift=(VLIFT if MODE == "lift" else None),
    threads=O.numThreads, yade_version=yade.config.version if hasattr(yade, "config") else "?",
    box_L=L, box_depth=DEPTH, box_H=H, ridge=RIDGE, fill_height_after_deposition=fill_height,
    dt=DT, dt_factor=DT_FACTOR, m_clump=m_clump, cn_pp=cn_pp, cn_pw=cn_pw,
    iterations_generation=it_gen, iterations_collapse=it_col,
    sim_time_generation=it_gen * DT, sim_time_collapse=O.time - state["tsim0"],
    wall_seconds_generation=round(wall_gen, 2), wall_seconds_collapse=round(wall_col, 2),
    iter_per_s=round(ips_all, 2), iter_per_s_generation=round(ips_gen, 2), iter_per_s_collapse=round(ips_col, 2),
    cundall_number=round(N * ips_all, 1), cundall_number_per_sphere=round(n_spheres * ips_all, 1),
    bench_steps_static=BENCH_STEPS, wall_seconds_bench=round(wall_bench, 2), iter_per_s_static=round(ips_bench, 2),
    real_interactions_static=n_int_bench, loadavg_1min_after_bench=round(loadavg_bench, 2),
    loadavg_1min_end=round(os.getloadavg()[0], 2),
    cundall_number_static=round(N * ips_bench, 1), cundall_number_static_per_sphere=round(n_spheres * ips_bench, 1),
    cundall_number_collapse=round(N * ips_col, 1), cundall_number_collapse_per_sphere=round(n_spheres * ips_col, 1),
    aor_deg=round(aor, 3), aor_std_deg=round(aor_std, 3), aor_slope_a1=a1, aor_intercept_b1=b1, aor_npoints=npts,
    aor_bins=[nx, ny], lost_particles=state["lost"], remaining_clumps=n_alive,
    coordination_number=round(Z, 4), clump_clump_contacts=len(pairs), wall_contacts=n_pw,
    stop_generation=gen_stop, stop_collapse=state["stop"], final_ke=state["ke"], final_unbalanced=state["unb"],
)
line = json.dumps(result)
print("RESULT " + line, flush=True)
if OUT:
    with open(OUT, "a") as f:
        f.write(line + "\n")
