"""OpenMP's wait policy and a PPO-sized update on a busy machine: python scripts/omp_wait_probe.py [hogs=2] [steps=100].

Times one Adam step of a 61-256-256-14 MLP on a 512-row minibatch (the shape of nasra's PPO minibatch) with torch
on 1 and on 2 threads, under OpenMP's default wait policy (libgomp spins at a barrier for a while) and under
OMP_WAIT_POLICY=PASSIVE (it sleeps), each in a fresh process, while `hogs` busy-looping processes occupy the cores
(as an eval or a second training would; hogs=0: an idle machine). Median of three repeats, ms per step.
nasra sets PASSIVE when it is imported (nasra/__init__.py); this probe is why (reports/README.md, session 29).
"""

from __future__ import annotations

import os
import subprocess
import sys

CHILD = """
import time, torch
torch.manual_seed(0)
net = torch.nn.Sequential(torch.nn.Linear(61, 256), torch.nn.Tanh(), torch.nn.Linear(256, 256), torch.nn.Tanh(),
                          torch.nn.Linear(256, 14))
opt = torch.optim.Adam(net.parameters(), 3e-4)
x = torch.randn(512, 61)
def steps(n):
    for _ in range(n):
        loss = net(x).square().mean(); opt.zero_grad(); loss.backward(); opt.step()
for threads in (1, 2):
    torch.set_num_threads(threads)
    steps(5)
    times = []
    for _ in range(3):
        t0 = time.perf_counter(); steps({steps}); times.append((time.perf_counter() - t0) / {steps})
    print(threads, sorted(times)[1] * 1e3)
"""


def main(argv: list[str]) -> None:
    args = dict(a.split("=", 1) for a in argv)
    hogs, steps = int(args.get("hogs", 2)), int(args.get("steps", 100))
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(hogs)]
    try:
        print(f"{hogs} busy processes beside; ms per minibatch step (median of 3 x {steps})")
        for policy in ("default", "PASSIVE"):
            env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"} | ({"OMP_WAIT_POLICY": policy} if policy != "default" else {})
            out = subprocess.run([sys.executable, "-c", CHILD.replace("{steps}", str(steps))], env=env, capture_output=True, text=True, check=True)
            for line in out.stdout.split("\n"):
                if line:
                    threads, ms = line.split()
                    print(f"  OMP_WAIT_POLICY={policy:<8} {threads} thread(s): {float(ms):7.2f} ms")
    finally:
        for p in busy:
            p.kill()


if __name__ == "__main__":
    main(sys.argv[1:])
