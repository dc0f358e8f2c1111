"""What the soak scripts measure a process with (soak-hostile.py, soak-cockpit.py)."""


def rss_kb(pid):
    """Resident memory of process `pid`, kB (0 once it is gone)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def pct(v, q):
    """The q-quantile of v (NaN when empty)."""
    if not v:
        return float("nan")
    v = sorted(v)
    return v[min(len(v) - 1, int(q * len(v)))]
