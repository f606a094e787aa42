"""The seed model in Python: derive the law, fly it at 1 kHz beside the assigned linear loop, plot."""
import sys

import matplotlib.pyplot as plt

import hofa

spec = sys.argv[1] if len(sys.argv) > 1 else "models/planar_quadrotor.yaml"
summary = hofa.derive(spec, out_dir="build/example")  # the C++ header to deploy, and the summary
print(summary["method"], "| psi (30) =", summary["psi"][0], "| wrote", summary["written"])

law = hofa.compile(spec)  # the JIT-compiled law (hofa sim's cache)
run = hofa.simulate(law, duration=10, rate=1000, noise=1e-4)
for name, m in run.metrics["outputs"].items():
    print(f"{name}: rms error {m['rms_error']:.3e}, deviation from the linear loop {m['max_deviation_from_linear']:.2e}")

fig, axes = plt.subplots(len(law.output_names), 1, sharex=True, figsize=(8, 6))
for o, (name, ax) in enumerate(zip(law.output_names, axes)):
    ax.plot(run.t, run.reference[:, o], "k--", label=f"{name}_ref")
    ax.plot(run.t, run.output[:, o], label=f"{name} (hofa)")
    ax.plot(run.t, run.linear_output[:, o], ":", label=f"{name} (assigned linear loop)")
    ax.set_ylabel(name)
    ax.legend(loc="upper right")
axes[-1].set_xlabel("t [s]")
fig.savefig("seed_in_python.png", dpi=100)
print("wrote seed_in_python.png")
