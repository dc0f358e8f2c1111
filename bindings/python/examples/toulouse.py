"""docs/PYTHON.md's worked example: a flight-inspection aircraft at Toulouse-Blagnac (the
`traffic` package's `calibration/toulouse` sample), forecast two minutes ahead with ASCENT and
with constant velocity, drawn over what it really flew. The embedded default trained on the first
75 % of this flight (LFBO is one of its 19 real fields): the forecast and the scores are from the
last quarter, which it did not train on.

    pip install bindings/python traffic matplotlib
    python bindings/python/examples/toulouse.py [OUT.png]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from traffic.data.samples import toulouse  # noqa: E402  (a traffic Flight, 5 s samples)

import ascent  # noqa: E402

LFBO = Path(__file__).resolve().parents[3] / "scenes" / "lfbo.json"
# The flight runs from 07:18:50 to 10:46:25. scripts/lofo.py trained the default on its first 75 %
# (to 09:54:31); its windows from 09:56:42 (one window later) only validated. AT is the first
# whole five minutes after that with the aircraft within 15 km of the threshold, below 4,000 ft.
LAST_QUARTER = pd.Timestamp("2017-06-16 09:56:42", tz="UTC")
AT = pd.Timestamp("2017-06-16 10:00:00", tz="UTC")

p = ascent.Predictor(backend="cpu")  # the embedded h11-k5 model
print(p.describe())

# 1. Forecast from AT with the ten minutes before it (a traffic Flight goes in as it is).
before = toulouse.between(AT - pd.Timedelta(minutes=10), AT + pd.Timedelta(seconds=1))
fc = p.predict_tracks(before, scene=LFBO, at=AT)
print(fc.groupby("rank").probability.first())

# 2. What the aircraft really flew in the next two minutes, and constant velocity from its last
#    two seconds (the tracks at 1 Hz, as the model saw them: linear between the 5 s samples).
truth = toulouse.between(AT, AT + pd.Timedelta(seconds=120)).data
track = before.data.set_index("timestamp")[["latitude", "longitude"]]
sec = track.resample("1s").mean().interpolate()
v = sec.iloc[-1] - sec.iloc[-2]  # degrees per second
steps = fc[fc["rank"] == 0].t_s.to_numpy()
cv = pd.DataFrame({c: sec.iloc[-1][c] + v[c] * steps for c in ("latitude", "longitude")})

# 3. The figure: history, the K modes (width by probability), constant velocity, the truth.
fig, ax = plt.subplots(figsize=(7, 6))
ax.plot(track.longitude, track.latitude, color="0.6", lw=1, label="track (10 min)")
for rank, m in fc.groupby("rank"):
    ax.plot(m.longitude, m.latitude, lw=1 + 6 * m.probability.iloc[0], color="tab:blue",
            alpha=0.8, label=f"ASCENT modes (p = {m.probability.iloc[0]:.2f} ...)" if rank == 0 else None)
ax.plot(cv.longitude, cv.latitude, "--", color="tab:orange", lw=2, label="constant velocity")
ax.plot(truth.longitude, truth.latitude, color="k", lw=2, label="what it flew")
ax.set(xlabel="longitude", ylabel="latitude", title=f"{toulouse.callsign} at LFBO, {AT:%H:%M} UTC + 2 min")
ax.set_aspect(1 / 0.72)
ax.legend(loc="best", fontsize=8)
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "toulouse.png", dpi=80, bbox_inches="tight")

# 4. Over the last quarter, in the terminal area (within 15 km of the runway threshold, below
#    4,000 ft): minADE/minFDE (km) of the model against constant velocity.
near = dict(scene=LFBO, radius_km=15, ceiling_ft=4000)
last = toulouse.after(LAST_QUARTER)
model = ascent.evaluate(last, backend="cpu", **near)
cv_scores = ascent.evaluate(last, baseline="cv", **near)
for name, s in (("ASCENT (K = 5)", model), ("constant velocity", cv_scores)):
    print(f"{name:18} minADE {s['min_ade_km']:.3f} km  minFDE {s['min_fde_km']:.3f} km  "
          f"({s['windows']} windows)")
