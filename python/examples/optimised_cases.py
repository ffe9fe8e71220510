"""The optimised cases of section 6.1 (the README's table), and one figure.

    python examples/optimised_cases.py [FIGURE.png]

Optimises the three shipped cases (free base with motor-torque limits; the same with a joint
speed limit; a controlled base with motor-torque and base-wrench limits) and prints, for each,
T_f, the gain over the initial guess η0, the optimal η and what binds (peak / limit). With
matplotlib installed it also draws the motor torques of case 1 against their limits (to
FIGURE.png, default optimised_case1.png); without it the figure is skipped.
"""

import sys
from pathlib import Path

import numpy as np

import flextraj

ROOT = Path(__file__).resolve().parents[2]
CASES = [
    ("1: free base, τ_m ≤ 75/50 N·m", "case1_free.toml"),
    ("2: case 1 + \\|q̇\\| ≤ 0.1 rad/s", "case2_free_speed.toml"),
    ("3: controlled base, τ_m, \\|n_b\\| ≤ 1500 N·m, \\|f_b\\| ≤ 200 N", "case3_controlled.toml"),
]


def binds(summary):
    """'τ_m of w0 99.99 %; …' from the binding constraints, largest first."""
    symbol = {"motor_torque": "τ_m", "joint_speed": "q̇", "base_wrench": ""}
    parts = []
    for b in sorted(summary["binding"], key=lambda b: -b["ratio"]):
        name = b["name"].replace("left_", "")
        what = f"{symbol[b['constraint']]} of {name}" if symbol[b["constraint"]] else name
        parts.append(f"{what} {100 * b['ratio']:.2f} %")
    return "; ".join(parts)


def main():
    results = []
    print("| case | T_f | gain | η = [v, a, j, s] | what binds (peak / limit) |")
    print("|---|---|---|---|---|")
    for label, file in CASES:
        plan = flextraj.optimize(flextraj.Scenario.load(ROOT / "scenarios" / file))
        s = plan.summary
        v, a, j, sn = s["eta"]
        print(
            f"| {label} | {s['T_f']:.3f} s | {s['gain_percent']:.1f} % | "
            f"[{v:.4f}, {a:.4f}, {j:.4f}, {sn:.0f}] | {binds(s)} |"
        )
        results.append((file, plan))
    print(f"initial guess η0 = {list(flextraj.Scenario.load(ROOT / 'scenarios' / 'case1_free.toml').eta)}, "
          f"T_f = {results[0][1].summary['initial']['T_f']:.3f} s")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no figure")
        return
    out = sys.argv[1] if len(sys.argv) > 1 else "optimised_case1.png"
    plan = results[0][1]
    names = plan.summary["joints"]
    limits = plan.summary["limits"]["motor_torque"]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for i, name in enumerate(names):
        (line,) = ax.plot(plan.t, plan.tau_m[:, i], label=name, lw=1.2)
        ax.axhline(limits[i], color=line.get_color(), ls=":", lw=0.8)
        ax.axhline(-limits[i], color=line.get_color(), ls=":", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("τ_m [N·m]")
    ax.set_title(f"Case 1 optimised: T_f = {plan.duration:.3f} s (limits dotted)")
    ax.legend(ncol=4, fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"figure -> {out}")


if __name__ == "__main__":
    main()
