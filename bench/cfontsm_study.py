"""Why does ``cfontsm`` lose where it loses? Measurements on the train family (never the test
family) with the shipped gains (or ``--gains`` files over them).

    python bench/cfontsm_study.py [--family train] [--gains F ...] [--json results/study.json]

1. ``Mbar`` against the real inertia: the joint-side inertias of the family's plants (motor side
   J, link side M_jj(q) + J over the reference's range of q2), and each TDE controller's family
   figures with its ``mbar`` scaled by 0.5 ... 2.
2. Measurement noise: each controller with the family's encoders as drawn, and with ideal ones
   (no quantisation, no noise): what the encoders cost each law.
3. The law's terms: on four plants (the heaviest payload, the noisiest encoder, the longest loop
   delay, the softest cable), the RMS over the scored window of each torque term of the
   sliding-mode laws: ``Mbar a1 D^(l1+1)[sig(e)^b1]``, ``Mbar a2 D^l2[sig(e)^b2]``, the
   reaching term ``Mbar (K1 s + K2 sig(s)^gamma)``, ``N_hat``, and the torque's step-to-step
   change (chattering). The terms are recomputed from the run's errors by one-term manifolds of
   the same gains (their sum is the law's ``v``: checked).
4. Payload: the train family's base with 0 ... 0.9 kg at the tip, nothing else changed.
5. The TDE low-pass (the usual prefilter on ``N_hat``, 50 Hz in every shipped set, not searched):
   each TDE controller's family figures with it off and at 20, 50, 100, 200 Hz.

Figures: per-plant RMSE is the mean of the joints (rad, printed in mrad); the family objective
is the tuner's (mean + mean of the worst 20 % of the per-plant scores).
"""

from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path

import numpy as np

from cfontsm_ros.control import CONTROLLERS
from cfontsm_ros.control.manifold import Manifold
from cfontsm_ros.offline import paired
from cfontsm_ros.offline.family import Family
from cfontsm_ros.offline.lockstep import evaluate
from cfontsm_ros.offline.tune import family_objective, objective

TDE = ("cfontsm", "fontsm_integral", "fontsm_derivative", "tdc_pd")
MBAR_SCALES = (0.5, 0.7, 1.0, 1.4, 2.0)


def _figures(ms, scenarios) -> dict:
    r = paired.plant_rmse(ms)
    score = family_objective([objective(m, sc.metrics_window[1] - sc.metrics_window[0]) for m, sc in zip(ms, scenarios)])
    return {"objective": score, "median_mrad": 1e3 * float(np.median(r)), "worst_mrad": 1e3 * float(np.max(r)),
            "diverged": int(np.isinf(r).sum())}


def inertias(scenarios) -> dict:
    """Joint-side inertia per joint (kg m^2): motor J, and link M_jj + J over q2 in [-0.6, 0.6] rad."""
    out = {"J": [], "link_min": [], "link_max": []}
    for sc in scenarios:
        arm = sc.make_plant()
        m = np.array([[arm.arm.inertia(q2)[0], arm.arm.inertia(q2)[2]] for q2 in np.linspace(-0.6, 0.6, 13)])
        out["J"].append(list(arm.cable.J))
        out["link_min"].append((m.min(axis=0) + arm.cable.J).tolist())
        out["link_max"].append((m.max(axis=0) + arm.cable.J).tolist())
    return {k: [float(np.min(v, axis=0)[j]) if k == "link_min" else float(np.max(v, axis=0)[j])
                if k == "link_max" else float(np.mean(v, axis=0)[j]) for j in range(2)] for k, v in out.items()}


def mbar_sweep(scenarios, gain_files) -> dict:
    from cfontsm_ros.config import controller_gains
    out = {}
    for kind in TDE:
        mbar = np.asarray(controller_gains(kind, gain_files)["mbar"], float)
        sets = [{"mbar": (k * mbar).tolist()} for k in MBAR_SCALES]
        rows = evaluate(kind, sets, scenarios, gain_files)
        out[kind] = {"mbar": mbar.tolist(), "scales": {str(k): _figures(ms, scenarios) for k, ms in zip(MBAR_SCALES, rows)}}
    return out


def noise(scenarios, gain_files) -> dict:
    ideal = []
    for sc in scenarios:
        sc = copy.deepcopy(sc)
        sc.sensors = {**sc.sensors, "encoder_resolution_deg": 0.0, "noise_std_deg": 0.0}
        ideal.append(sc)
    out = {}
    for kind in CONTROLLERS:
        out[kind] = {"as_drawn": _figures(evaluate(kind, [{}], scenarios, gain_files)[0], scenarios),
                     "ideal_encoders": _figures(evaluate(kind, [{}], ideal, gain_files)[0], ideal)}
    return out


def terms(fam: Family, gain_files) -> dict:
    """RMS of each torque term on four telling plants, from scalar runs."""
    d = [fam.draws(i) for i in range(fam.plants)]
    picks = {"heaviest payload": int(np.argmax([x.get("payload", 0) for x in d])),
             "noisiest encoder": int(np.argmax([x.get("noise_std_deg", 0) for x in d])),
             "longest delay": int(np.argmax([x.get("delay_steps", 1) + 1e3 * x.get("lag_s", 0) for x in d])),
             "softest cable": int(np.argmin([min(x.get("stiffness_scale", [1, 1])) for x in d]))}
    out = {}
    for what, i in picks.items():
        sc = fam.scenario(i)
        out[what] = {"plant": sc.name}
        for kind in ("cfontsm", "fontsm_integral"):
            out[what][kind] = _terms_of(sc, kind, gain_files)
    return out


def _terms_of(sc, kind, gain_files) -> dict:
    ctrl = sc.controller(kind, gain_files)
    g = ctrl.gains
    plant, enc, act = sc.make_plant(), sc.make_encoder(), sc.make_actuator()
    t = np.arange(int(round(sc.duration / sc.dt))) * sc.dt
    q_d, dq_d, ddq_d = sc.make_reference().sample(t)
    names = {"cfontsm": {"derivative": ("a1", "lambda1", "b1"), "integral": ("a2", "lambda2", "b2")},
             "fontsm_integral": {"integral": ("a", "lambda", "b")}}[kind]
    parts = {}
    for term, (a, lam, b) in names.items():
        kw = {"a1": g[a], "l1": g[lam], "b1": g[b]} if term == "derivative" else {"a2": g[a], "l2": g[lam], "b2": g[b]}
        parts[term] = Manifold(2, sc.dt, **kw)
    rows = {k: [] for k in ("tau", "n_hat", "reach", *names)}
    check = 0.0
    ctrl.reset()
    for k in range(t.size):
        tau = ctrl.update(t[k], enc.measure(plant.q, sc.dt), q_d[k], dq_d[k], ddq_d[k])
        e, de, s = ctrl.signals["e"], ctrl.signals["de"], np.array(ctrl.signals["s"])
        v = 0.0
        for term, m in parts.items():
            vt = np.array(m.update(e, de)[1])
            rows[term].append(g["mbar"] * vt)
            v = v + vt
        reach = g["k1"] * s + g["k2"] * np.sign(s) * np.abs(s) ** g["gamma"]
        rows["reach"].append(g["mbar"] * reach)
        rows["n_hat"].append(np.array(ctrl.signals["N_hat"]))
        rows["tau"].append(tau)
        raw = np.array(ctrl.signals["N_hat"]) + g["mbar"] * (ddq_d[k] + v + reach)
        if not ctrl.saturated[0] and not ctrl.saturated[1]:
            check = max(check, float(np.max(np.abs(raw - tau))))
        plant.step(act.apply(tau, sc.dt), sc.dt)
    sel = (t >= sc.metrics_window[0]) & (t <= sc.metrics_window[1])
    out = {k: np.sqrt(np.mean(np.array(v)[sel] ** 2, axis=0)).tolist() for k, v in rows.items()}
    out["chattering"] = np.sqrt(np.mean(np.diff(np.array(rows["tau"])[sel], axis=0) ** 2, axis=0)).tolist()
    out["terms_sum_check_Nm"] = check  # the recomputed terms reproduce the law's torque
    return out


def payload(fam: Family, gain_files) -> dict:
    masses = (0.0, 0.3, 0.6, 0.9)
    scs = []
    for m in masses:
        sc = copy.deepcopy(fam.base)
        sc.name, sc.plant = f"payload {m}", {**sc.plant, "payload": m}
        scs.append(sc)
    out = {}
    for kind in CONTROLLERS:
        ms = evaluate(kind, [{}], scs, gain_files)[0]
        out[kind] = {str(m): 1e3 * float(r) for m, r in zip(masses, paired.plant_rmse(ms))}
    return out


def cutoff(scenarios, gain_files) -> dict:
    hz = (0.0, 20.0, 50.0, 100.0, 200.0)
    out = {}
    for kind in TDE:
        rows = evaluate(kind, [{"tde_cutoff_hz": [f, f]} for f in hz], scenarios, gain_files)
        out[kind] = {str(f): _figures(ms, scenarios) for f, ms in zip(hz, rows)}
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--family", default="train")
    p.add_argument("--gains", action="append", default=[])
    p.add_argument("--json")
    args = p.parse_args()
    fam = Family.load(args.family)
    scs = fam.scenarios()
    res = {"family": fam.name, "inertia": inertias(scs)}
    inertia = {k: np.round(v, 4).tolist() for k, v in res["inertia"].items()}
    print(f"joint-side inertia (kg m^2), family {fam.name}: motor J {inertia['J']},"
          f" link M_jj + J {inertia['link_min']} .. {inertia['link_max']}")
    res["mbar"] = mbar_sweep(scs, args.gains)
    print("\n1. mbar scaled (family objective / median / worst mrad / diverged):")
    for kind, r in res["mbar"].items():
        print(f"  {kind:<18} mbar {np.round(r['mbar'], 4).tolist()}: " + "  ".join(
            f"x{k}: {v['objective']:.4f} / {v['median_mrad']:.3f} / {v['worst_mrad']:.3f} / {v['diverged']}"
            for k, v in r["scales"].items()))
    res["noise"] = noise(scs, args.gains)
    print("\n2. encoders as drawn vs ideal (median / worst mrad):")
    for kind, r in res["noise"].items():
        a, b = r["as_drawn"], r["ideal_encoders"]
        print(f"  {kind:<18} {a['median_mrad']:.3f} / {a['worst_mrad']:.3f}"
              f"   ideal {b['median_mrad']:.3f} / {b['worst_mrad']:.3f}")
    res["terms"] = terms(fam, args.gains)
    print("\n3. RMS of the torque terms (N m, joint 1 / joint 2):")
    for what, r in res["terms"].items():
        print(f"  {what} ({r['plant']}):")
        for kind in ("cfontsm", "fontsm_integral"):
            print(f"    {kind:<16} " + "  ".join(f"{k} {v[0]:.3f}/{v[1]:.3f}" for k, v in r[kind].items()
                                                 if k != "terms_sum_check_Nm")
                  + f"  (sum check {r[kind]['terms_sum_check_Nm']:.1e} N m)")
    res["payload"] = payload(fam, args.gains)
    print("\n4. base plant with a payload (RMSE mrad, mean of joints), kg: " + ", ".join(res["payload"]["pid"]))
    for kind, r in res["payload"].items():
        print(f"  {kind:<18} " + "  ".join(f"{v:.3f}" for v in r.values()))
    res["tde_cutoff"] = cutoff(scs, args.gains)
    print("\n5. TDE low-pass cutoff, Hz (family objective / median / worst mrad / diverged):")
    for kind, r in res["tde_cutoff"].items():
        print(f"  {kind:<18} " + "  ".join(f"{k}: {v['objective']:.4f} / {v['median_mrad']:.3f} / {v['worst_mrad']:.3f}"
                                           f" / {v['diverged']}" for k, v in r.items()))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
