"""The inertial profiler (issue 12): raw channels -> road profiles, and profile agreement.

Validation on a synthetic rig (dr.simulate_rig): known roads driven by the project's quarter
car, the beam on the body, the channels produced exactly and degraded to the paper's
resolutions (lasers 0.01 mm, 200 mm range) with accelerometer noise and bias. The truth an
ideal profiler would report is the road under each laser averaged over the output intervals
(RigTruth.profile); the reconstruction is compared with it after the same high-pass
(ASTM E950: the profile "should agree with actual elevation measurements that are subjected
to the same filtering").
"""
import io
import math
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest

import dynrough as dr
from dynrough import _core

scipy_signal = pytest.importorskip("scipy.signal")

DX = 0.05
CUT = 91.44


def bandpass(z, dx=DX, long=50.0, short=0.5):
    """Zero-phase 4th-order Butterworth band-pass between the wavelengths long and short [m]
    (the issue's 0.5-50 m waveband), by scipy: an independent filter."""
    sos = scipy_signal.butter(4, [dx / long * 2, dx / short * 2], "bandpass", output="sos")
    return scipy_signal.sosfiltfilt(sos, z, padtype="odd", padlen=min(z.size - 1, int(long / dx)))


def highpass_truth(ref, order=2, cutoff=CUT, dx=DX):
    """The truth through the profiler's own zero-phase high-pass, computed by scipy."""
    sos = scipy_signal.butter(order, 2 * dx / cutoff, "highpass", output="sos")
    return scipy_signal.sosfiltfilt(sos, ref, padtype="odd",
                                    padlen=min(ref.size - 1, int(round(cutoff / dx))))


def scores(tracks, truth, *, min_length=300.0):
    """Per valid stretch of every track: (IRI error, band RMS error ratio, agreement).
    Stations within one cut-off of a stretch's ends are left out of the RMS (the high-pass
    start-up transient, the same in the truth filtered alike but sensitive to the first
    samples); IRI and agreement use the whole stretch."""
    out = []
    m = int(CUT / DX)
    for k, name in enumerate(tracks.names):
        for seg in tracks.segments(name, min_length=min_length):
            ref = truth.profile(k, seg.x, DX)
            refp = dr.Profile(ref, DX, x0=seg.x0)
            refh = highpass_truth(ref)
            e, rb = bandpass(seg.z - refh), bandpass(refh)
            inner = slice(m, -m)
            iri_err = dr.iri(seg) / dr.iri(refp) - 1
            rms = e[inner].std() / rb[inner].std()
            agree = dr.profile_agreement(refp, seg).rating
            out.append((name, seg.x0, seg.length, iri_err, rms, agree))
    return out


def roads(cls, seed, length=2600.0, n=2):
    if cls == "two-slope":   # the paper's law, n0 = 1 cycle/m, w1 = 2.5, w2 = 1.8
        model = dr.TwoSlope(Gq_n0=2e-7, n0=1.0, w1=2.5, w2=1.8)
    else:
        model = dr.ISO8608(cls)
    return [dr.synthesize(model, length=length, dx=0.01, seed=seed + i,
                          n_range=(0.005, 20.0)) for i in range(n)]


# accelerate from 18 km/h, cruise at 90, brake to a stop, stand, pull away, cruise at 79
STOP_RUN = ([0, 10, 40, 50, 55, 65, 110], [5, 25, 25, 0, 0, 22, 22])


# ---------------------------------------------------------------------------
# filters
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("order", range(1, 9))
@pytest.mark.parametrize("hp", [True, False])
def test_butterworth_design_matches_scipy(order, hp):
    # both are the prewarped bilinear transform of the analogue Butterworth filter: the
    # responses agree to rounding (1e-12 absolute on |H| <= 1)
    ours = _core._butter_sos(order, 0.013, hp)
    ref = scipy_signal.butter(order, 0.026, "highpass" if hp else "lowpass", output="sos")
    _, h1 = scipy_signal.sosfreqz(ours, worN=2048)
    _, h2 = scipy_signal.sosfreqz(ref, worN=2048)
    assert np.abs(h1 - h2).max() < 1e-12


def test_zero_phase_matches_scipy_sosfiltfilt():
    rng = np.random.default_rng(4)
    x = np.cumsum(rng.standard_normal(20000)) * 1e-3
    for order in (1, 2, 4):
        sos = _core._butter_sos(order, DX / CUT, True)
        y = _core._sos_filtfilt(sos, x, 1829)
        y2 = scipy_signal.sosfiltfilt(sos, x, padtype="odd", padlen=1829)
        # the same arithmetic in another order: rounding, 1e-12 of the signal's scale
        assert np.abs(y - y2).max() < 1e-12 * np.abs(x).max()


@pytest.mark.parametrize("wavelength", [20.0, 60.0, CUT, 150.0, 400.0])
def test_highpass_measured_response_matches_design(wavelength):
    """The spatial high-pass: response to a long sinusoid, measured, against the design
    |H(f)|^2 = 1 / (1 + (tan(pi wn) / tan(pi f))^(2N)) (zero-phase: phase 0; causal: the
    phase of the bilinear-mapped analogue poles, computed from the poles, not the
    coefficients). The sinusoid spans whole periods, the transient ends are cut: the fit is
    exact to about 1e-9."""
    n = int(round(40 * wavelength / DX))
    f = DX / wavelength                     # cycles per sample
    k = 2 * np.pi * f
    x = np.cos(k * np.arange(n))
    order = 2
    sos = _core._butter_sos(order, DX / CUT, True)
    K = math.tan(math.pi * DX / CUT)
    t = math.tan(math.pi * f)
    design = 1.0 / math.sqrt(1.0 + (K / t) ** (2 * order))
    # zero phase: magnitude |H|^2, phase 0
    y = _core._sos_filtfilt(sos, x, int(round(CUT / DX)))
    mid = slice(n // 4, 3 * n // 4)
    i = np.arange(n)[mid]
    A = np.stack([np.cos(k * i), np.sin(k * i)], 1)
    c, s = np.linalg.lstsq(A, y[mid], rcond=None)[0]
    assert abs(np.hypot(c, s) / design ** 2 - 1) < 1e-6
    assert abs(math.atan2(s, c)) < 1e-6
    # causal: H(s) = prod s^2 / (s^2 + 2 zeta_m s + 1) at s = i t / K
    sv = 1j * t / K
    H = np.prod([sv ** 2 / (sv ** 2 + 2 * math.sin(math.pi * (2 * m + 1) / (2 * order)) * sv + 1)
                 for m in range(order // 2)])
    zi = np.zeros(2 * len(sos))
    y, _ = _core._sos_filter(sos, x, zi)
    c, s = np.linalg.lstsq(A, y[mid], rcond=None)[0]
    meas = c - 1j * s               # y = Re(M e^{i k i}) = c cos + s sin  ->  M = c - i s
    assert abs(abs(meas) / abs(H) - 1) < 1e-6
    assert abs(np.angle(meas / H)) < 1e-6


@pytest.mark.parametrize("wavelength", [2.0, 10.0, 40.0])
def test_pipeline_response_matches_design(wavelength):
    """The whole chain on a sinusoidal road under a still beam: output amplitude and phase
    against the product of the designs -- box average sinc(dx / L), zero-phase high-pass
    |H|^2, the front end's s^2 / (s + w_t)^2 at f = v / L (w_t = 2 pi 0.0009 Hz)."""
    v, fs, amp = 20.0, 2000.0, 0.003
    T = 20 * (wavelength * 10 + 200) / v
    n = int(T * fs)
    t = np.arange(n) / fs
    d = v * t
    h = 0.1 - amp * np.sin(2 * np.pi * d / wavelength)
    rec = dr.InertialRecord(t, h, np.full(n, dr.inertial.G), distance=d)
    tr = dr.inertial_profile(rec, dx=DX)
    p = tr["centre"]
    ft = dr.inertial.DEFAULT_MIN_SPEED / (50 * CUT)
    s = 1j * 2 * np.pi * v / wavelength
    front = s ** 2 / (s + 2 * np.pi * ft) ** 2
    K = math.tan(math.pi * DX / CUT)
    tt = math.tan(math.pi * DX / wavelength)
    hp2 = 1.0 / (1.0 + (K / tt) ** 4)
    design = amp * np.sinc(DX / wavelength) * hp2 * front
    mid = slice(p.z.size // 4, 3 * p.z.size // 4)
    x = p.x[mid]
    A = np.stack([np.cos(2 * np.pi * x / wavelength), np.sin(2 * np.pi * x / wavelength)], 1)
    c, sn = np.linalg.lstsq(A, p.z[mid], rcond=None)[0]
    meas = sn + 1j * c               # z = Im(M e^{i k x}) = Re(M) sin + Im(M) cos
    # the road is linear between the time samples, 1 cm apart: the mean of the chords of a
    # sinusoid is the trapezoid rule's, low by (k 1 cm)^2 / 12 relative (8.2e-5 at 2 m);
    # the fit over whole periods is exact otherwise (1e-6 allowed for it)
    chord = (2 * np.pi / wavelength * v / fs) ** 2 / 12
    assert abs(abs(meas) / abs(design) - 1) < chord + 1e-6
    assert abs(np.angle(meas / design)) < 1e-6


@pytest.mark.parametrize("cls", list("ABCD"))
def test_cutoff_changes_iri_by_less_than_half_a_percent(cls):
    # the bound, on 2 km ISO roads (all wavelengths to 1/(2 km) present)
    road = dr.synthesize(dr.ISO8608(cls), length=2000.0, dx=DX, seed=ord(cls))
    sos = _core._butter_sos(2, DX / CUT, True)
    hp = dr.Profile(_core._sos_filtfilt(sos, road.z, int(round(CUT / DX))), DX)
    assert abs(dr.iri(hp) / dr.iri(road) - 1) < 0.005


# ---------------------------------------------------------------------------
# the synthetic rig
# ---------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("cls", ["A", "C", "D", "two-slope"])
def test_rig_recovers_the_road(cls):
    """Two wheel paths and a centre laser, two accelerometers (roll), a run that accelerates,
    brakes to a stop, stands and pulls away; the paper's resolutions. The issue's bounds:
    IRI within 1 %, RMS error in 0.5-50 m <= 2 % of the road's, agreement >= 0.95 (measured
    here: IRI within 0.06 %, RMS 0.2-0.6 %, agreement >= 0.9995)."""
    rs = roads(cls, seed=10)
    rec, truth = dr.simulate_rig(rs, sensor_y=[-0.85, 0.0, 0.85], speed=STOP_RUN, duration=110,
                                 fs=4000.0, seed=3)
    tracks = dr.inertial_profile(rec, dx=DX)
    # the stop splits every track; flagged samples are the slow ones around it
    slow = tracks.speed < dr.inertial.DEFAULT_MIN_SPEED
    assert np.array_equal(tracks.low_speed, slow)
    stop = tracks.x[slow]
    assert slow.any() and stop.max() - stop.min() < 80.0     # braking and pulling away
    for n in tracks.names:
        segs = tracks.segments(n, min_length=300)
        assert len(segs) >= 2
        assert not any(s.x0 < stop.min() < s.x[-1] for s in segs)
    res = scores(tracks, truth)
    assert len(res) >= 6
    for name, x0, length, iri_err, rms, agree in res:
        assert abs(iri_err) < 0.01, (name, x0, iri_err)
        assert rms <= 0.02, (name, x0, rms)
        assert agree >= 0.95, (name, x0, agree)


@pytest.mark.slow
def test_rig_with_ten_times_the_noise_degrades_gracefully():
    """10x the laser resolution and noise (0.1 mm) and the accelerometer noise (0.05 m/s^2):
    measured IRI within 0.1 %, RMS error 0.5 %, agreement 0.9995 on class C; asserted with
    the issue's bounds, and the error must have grown (the noise shows) but less than 10x."""
    rs = roads("C", seed=20)
    base = dict(sensor_y=[-0.85, 0.85], speed=STOP_RUN, duration=110, fs=4000.0, seed=5)
    r1 = scores(dr.inertial_profile(dr.simulate_rig(rs, **base)[0], dx=DX),
                dr.simulate_rig(rs, **base)[1])
    rec, truth = dr.simulate_rig(rs, laser_resolution=1e-4, laser_noise=1e-4, accel_noise=5e-2,
                                 **base)
    r10 = scores(dr.inertial_profile(rec, dx=DX), truth)
    for a, b in zip(r1, r10):
        assert abs(b[3]) < 0.01 and b[4] <= 0.02 and b[5] >= 0.95, b
        assert a[4] < b[4] < 10 * a[4], (a, b)


HELD_OUT = {
    # car, fs, speed, lasers, accelerometers, noise factor, gravity
    "truck, 16 kHz, 5 lasers": (dr.QuarterCar.truck(), 16000.0, 25.0,
                                [-0.9, -0.45, 0.0, 0.45, 0.9], [-0.9, 0.9], 1.0, True),
    "golden car, 30-50 km/h, 1 laser": (dr.QuarterCar.golden(), 2000.0,
                                        ([0, 60], [30 / 3.6, 50 / 3.6]), [0.0], [0.0], 3.0, False),
    "passenger car, 120 km/h, 3 accelerometers, class C": (dr.QuarterCar.passenger_car(), 8000.0,
                                                  120 / 3.6, [-0.8, 0.8], [-0.8, 0.0, 0.8],
                                                  2.0, True),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(HELD_OUT))
def test_rig_held_out_runs(name):
    car, fs, speed, sy, ay, noise, grav = HELD_OUT[name]
    rs = roads("B" if "truck" in name else "C" if "class C" in name else "D", seed=len(name),
               length=1700.0,
               n=1 if len(sy) == 1 else 2)
    duration = 1500.0 / speed if np.ndim(speed) == 0 else 60.0
    rec, truth = dr.simulate_rig(rs, car=car, sensor_y=sy, accel_y=ay, speed=speed,
                                 duration=duration, fs=fs, laser_noise=1e-5 * noise,
                                 laser_resolution=1e-5 * noise, accel_noise=5e-3 * noise,
                                 gravity=grav, seed=7)
    res = scores(dr.inertial_profile(rec, dx=DX), truth)
    assert len(res) == len(sy)
    for r in res:
        assert abs(r[3]) < 0.01 and r[4] <= 0.02 and r[5] >= 0.95, r


def test_roll_needs_two_accelerometers():
    """Independent wheel paths make the beam roll: with two accelerometers the outer tracks
    are recovered; with one at the centre the roll goes uncorrected and the error is many
    times larger (measured about 100x)."""
    rs = roads("C", seed=30, length=900.0)
    kw = dict(sensor_y=[-0.85, 0.85], speed=22.0, duration=38.0, fs=2000.0, seed=1)
    rec2, truth = dr.simulate_rig(rs, accel_y=[-0.85, 0.85], **kw)
    rec1, _ = dr.simulate_rig(rs, accel_y=[0.0], **kw)
    e2 = scores(dr.inertial_profile(rec2, dx=DX), truth)
    e1 = scores(dr.inertial_profile(rec1, dx=DX), truth)
    assert max(r[4] for r in e2) < 0.01
    assert min(r[4] for r in e1) > 10 * max(r[4] for r in e2)


def test_streaming_chunks_equal_one_causal_pass_and_resume_from_pickle():
    rs = roads("C", seed=40, length=700.0)
    rec, truth = dr.simulate_rig(rs, sensor_y=[-0.85, 0.85], speed=20.0, duration=30.0,
                                 fs=2000.0, seed=2)
    whole = dr.inertial_profile(iter([rec]))
    cuts = [0, 7001, 19999, 40000, rec.n]
    chunks = [dr.InertialRecord(rec.t[a:b], rec.height[:, a:b], rec.accel[:, a:b],
                                distance=rec.distance[a:b], sensor_y=rec.sensor_y,
                                accel_y=rec.accel_y) for a, b in zip(cuts[:-1], cuts[1:])]
    # the first chunk sets the accelerometer offset: give it explicitly to both
    off = rec.accel.mean(axis=1)
    whole = dr.inertial_profile(iter([rec]), accel_offset=off)
    parts = dr.inertial_profile(chunks, accel_offset=off)
    assert np.array_equal(whole.z, parts.z, equal_nan=True)
    assert np.array_equal(whole.flags, parts.flags)
    # a stream pickled between chunks resumes where it stopped
    s = dr.InertialStream(accel_offset=off)
    out = [s.update(chunks[0]), s.update(chunks[1])]
    s = pickle.loads(pickle.dumps(s))
    out += [s.update(c) for c in chunks[2:]]
    assert np.array_equal(np.concatenate([o.z for o in out], axis=1), whole.z, equal_nan=True)
    # causal filtering: phase lag at long wavelengths, yet IRI within 1 % (measured 0.3 %)
    seg = whole["left"]
    ref = dr.Profile(truth.profile(0, seg.x, DX), DX, x0=seg.x0)
    assert abs(dr.iri(seg) / dr.iri(ref) - 1) < 0.01
    assert not whole.zero_phase


def test_chunk_seams_are_checked():
    rec, _ = dr.simulate_rig(roads("B", 1, length=300.0, n=1), speed=20.0, duration=5.0,
                             fs=1000.0)
    a = dr.InertialRecord(rec.t[:2000], rec.height[:, :2000], rec.accel[:, :2000],
                          distance=rec.distance[:2000])
    b = dr.InertialRecord(rec.t[2100:], rec.height[:, 2100:], rec.accel[:, 2100:],
                          distance=rec.distance[2100:])
    with pytest.raises(ValueError, match="chunk 1: starts at t"):
        dr.inertial_profile([a, b])
    with pytest.raises(ValueError, match="zero_phase=True needs the whole record"):
        dr.inertial_profile([a], zero_phase=True)


def test_laser_dropouts_are_flagged_and_split_only_that_track():
    rs = roads("C", seed=50, length=900.0)
    rec, truth = dr.simulate_rig(rs, sensor_y=[-0.85, 0.85], speed=20.0, duration=40.0,
                                 fs=2000.0, seed=4)
    h = rec.height.copy()
    h[1, 30000:31000] = np.nan          # 0.5 s = 10 m of no reading
    h[1, 50000:50400] = 0.35            # 4 m beyond the 200 mm range
    bad = dr.InertialRecord(rec.t, h, rec.accel, distance=rec.distance,
                            sensor_y=rec.sensor_y, accel_y=rec.accel_y)
    tracks = dr.inertial_profile(bad, dx=DX)
    nflag = np.count_nonzero(tracks.dropout[1])
    assert 10 / DX + 4 / DX - 4 <= nflag <= 10 / DX + 4 / DX + 4
    assert not tracks.dropout[0].any()
    assert len(tracks.segments("right")) == 3
    assert tracks["left"].z.size == tracks.n          # the other track is whole
    with pytest.raises(ValueError, match="segments"):
        tracks["right"]
    # the valid stretches of the broken track are still right
    for r in scores(tracks, truth, min_length=200.0):
        assert abs(r[3]) < 0.01 and r[5] >= 0.95, r


def test_a_road_beyond_the_laser_range_is_flagged_not_bridged():
    """Class E at 90 km/h moves the body by more than the 200 mm range relative to the road
    (heights measured -0.16 .. 0.29 m): those output intervals are drop-outs. The count of
    flagged intervals equals the count of intervals less than half covered by valid steps,
    computed here from the rig's heights (to 1 %: steps straddling an interval's end are
    counted whole here, split by length there)."""
    rs = roads("E", seed=10, length=1300.0, n=1)
    rec, truth = dr.simulate_rig(rs, speed=25.0, duration=50.0, fs=2000.0, seed=3)
    tracks = dr.inertial_profile(rec, dx=DX)
    h = rec.height[0]
    ok = (h >= 0) & (h <= 0.2)
    step_ok = ok[1:] & ok[:-1]
    mid = 0.5 * (rec.distance[1:] + rec.distance[:-1])
    b = np.floor((mid - rec.distance[0]) / DX).astype(int)
    keep = b < tracks.n
    cover = np.bincount(b[keep], weights=np.diff(rec.distance)[keep] * step_ok[keep],
                        minlength=tracks.n)
    expect = np.count_nonzero(cover < 0.5 * DX)
    got = np.count_nonzero(tracks.dropout[0])
    assert expect > 0.01 * tracks.n
    assert abs(got - expect) <= 0.01 * expect + 2
    assert all(np.isfinite(s.z).all() for s in tracks.segments(0))


def test_transverse_profile():
    rs = roads("C", seed=60, length=500.0)
    rec, truth = dr.simulate_rig(rs, sensor_y=[-0.85, -0.3, 0.3, 0.85], speed=20.0,
                                 duration=20.0, fs=2000.0)
    tracks = dr.inertial_profile(rec, dx=DX)
    y, z = tracks.transverse(200.0)
    assert y.tolist() == [-0.85, -0.3, 0.3, 0.85]
    assert z.shape == (4,) and np.isfinite(z).all()
    with pytest.raises(ValueError, match="x must be within"):
        tracks.transverse(1e6)


# ---------------------------------------------------------------------------
# agreement
# ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def long_road():
    return dr.synthesize(dr.ISO8608("C"), length=1200.0, dx=DX, seed=77)


def test_agreement_identical_and_scaled(long_road):
    a = dr.profile_agreement(long_road, long_road)
    assert a.rating == pytest.approx(1.0, abs=1e-14) and a.lag == 0.0
    # the rating penalises amplitude: 0.8 x the reference rates exactly 0.8 (and 1.25x too)
    for c in (0.8, 1.25):
        s = dr.Profile(c * long_road.z, DX)
        assert dr.profile_agreement(long_road, s).rating == pytest.approx(min(c, 1 / c), rel=1e-12)


def test_agreement_finds_the_shift(long_road):
    # the candidate starts 2.35 m later along the same road, with stations 2.35 m off
    k = 47
    ref = dr.Profile(long_road.z[:-k], DX)
    cand = dr.Profile(long_road.z[k:], DX)          # stations say 0, truly 2.35 m
    a = dr.profile_agreement(ref, cand)
    assert a.lag == pytest.approx(-k * DX)
    # the IRI filter of the candidate starts from its own initial slope: a transient of a few
    # metres at the start, 1e-3 of the rating at most on 1.2 km
    assert a.rating > 0.999


def test_agreement_drops_with_noise_as_expected(long_road):
    """y = x + white noise: E[rho] = 1 / (1 + r), r = sum nf^2 / sum xf^2 of the IRI-filtered
    noise and road (the cross term averages out: its spread is about 2 sqrt(r / N_eff), a few
    1e-3 here)."""
    rng = np.random.default_rng(8)
    prev = 1.0
    for sigma in (2e-4, 5e-4, 1e-3):
        noise = sigma * rng.standard_normal(long_road.z.size)
        y = dr.Profile(long_road.z + noise, DX)
        xf = _core._iri_filter(long_road.z, DX, 0.25, 11.0)
        nf = _core._iri_filter(noise, DX, 0.25, 11.0)
        expect = 1 / (1 + (nf @ nf) / (xf @ xf))
        got = dr.profile_agreement(long_road, y).rating
        assert abs(got - expect) < 0.01, (sigma, got, expect)
        assert got < prev
        prev = got


def test_agreement_of_unrelated_roads_is_low(long_road):
    # two independent roads: correlation ~ N(0, 1/N_eff), N_eff ~ 1.2 km / a few m ~ 300,
    # maximum over 200 shifts (about 50 independent) ~ 3 sigma ~ 0.17
    other = dr.synthesize(dr.ISO8608("C"), length=1200.0, dx=DX, seed=78)
    assert dr.profile_agreement(long_road, other).rating < 0.3


def test_agreement_in_a_named_band(long_road):
    a = dr.profile_agreement(long_road, long_road, band=(91.44, 8.0), order=3)
    assert a.rating == pytest.approx(1.0) and "91.44-8" in a.band
    b = dr.profile_agreement(long_road, dr.Profile(0.5 * long_road.z, DX), band=None)
    assert b.rating == pytest.approx(0.5)


# ---------------------------------------------------------------------------
# reading the raw channels, the command line
# ---------------------------------------------------------------------------

def _write_csv(path, rec, units_mm=True):
    with open(path, "w") as fh:
        fh.write("# dynrough inertial run (synthetic)\n")
        fh.write(f"# sensor_y = {', '.join(f'{v:g}' for v in rec.sensor_y)}\n")
        fh.write(f"# accel_y = {', '.join(f'{v:g}' for v in rec.accel_y)}\n")
        fh.write(f"# names = {', '.join(rec.names)}\n")
        hs = [f"h{k + 1}_mm" if units_mm else f"h{k + 1}" for k in range(rec.height.shape[0])]
        as_ = [f"a{j + 1}" for j in range(rec.accel.shape[0])]
        fh.write(",".join(["t", "distance"] + hs + as_) + "\n")
        h = rec.height * (1e3 if units_mm else 1.0)
        cols = np.vstack([rec.t, rec.distance, h, rec.accel]).T
        np.savetxt(fh, cols, delimiter=",", fmt="%.10g")


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory):
    rs = roads("C", seed=90, length=400.0)
    rec, truth = dr.simulate_rig(rs, sensor_y=[-0.8, 0.8], speed=20.0, duration=16.0,
                                 fs=1000.0, names=["left", "right"], seed=9)
    path = tmp_path_factory.mktemp("inertial") / "run.csv"
    _write_csv(path, rec)
    return path, rec


def test_read_inertial_round_trip(run_csv):
    path, rec = run_csv
    got = dr.read_inertial(path)
    assert got.names == ("left", "right") and got.sensor_y.tolist() == [-0.8, 0.8]
    # printed with 10 significant digits: heights in mm to 1e-10 relative
    assert np.allclose(got.height, rec.height, rtol=1e-9, atol=1e-12)
    # causal, so that an interval more or less at the end (distances printed to 10 digits)
    # cannot change earlier samples; the printed heights differ by 1e-10 relative
    a = dr.inertial_profile(got, zero_phase=False)["left"]
    b = dr.inertial_profile(rec, zero_phase=False)["left"]
    n = min(a.z.size, b.z.size)
    assert abs(a.z.size - b.z.size) <= 1 and np.abs(a.z[:n] - b.z[:n]).max() < 1e-7
    # chunks: the same as the causal pass over the whole record
    off = got.accel.mean(axis=1)
    c = dr.inertial_profile(dr.read_inertial(path, chunksize=3001), accel_offset=off)
    d = dr.inertial_profile(iter([got]), accel_offset=off)
    assert np.array_equal(c.z, d.z, equal_nan=True)


def test_read_inertial_reports_the_line(tmp_path, run_csv):
    path, _ = run_csv
    lines = path.read_text().splitlines()
    lines[20] = lines[20].replace(",", ",x", 1)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"bad.csv, line 21: column 2 is 'x"):
        dr.read_inertial(bad)
    (tmp_path / "cols.csv").write_text("t,distance,z1,a1\n0,0,0.1,9.8\n")
    with pytest.raises(ValueError, match="unknown column 'z1'"):
        dr.read_inertial(tmp_path / "cols.csv")
    (tmp_path / "noy.csv").write_text("t,speed,h1,h2,a1\n0,20,0.1,0.1,9.8\n0.01,20,0.1,0.1,9.8\n")
    with pytest.raises(ValueError, match="sensor_y is required"):
        dr.read_inertial(tmp_path / "noy.csv")


def test_cli_profile(tmp_path, run_csv):
    path, _ = run_csv
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "dynrough", "profile", str(path), "--out",
                        str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "left 0:" in r.stdout and "IRI" in r.stdout
    import json
    s = json.loads((out / "summary.json").read_text())
    assert set(s["tracks"]) == {"left", "right"}
    assert (out / "left_0.csv").exists()
    assert dr.read_profile(str(out / "left_0.csv")).dx == pytest.approx(DX)
    r = subprocess.run([sys.executable, "-m", "dynrough", "profile", str(tmp_path / "none.csv")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "error" in r.stderr     # a file error (2 is a usage error)


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------

def test_bad_input_names_the_argument():
    t = np.arange(100) / 100.0
    h = np.full(100, 0.1)
    a = np.full(100, 9.81)
    d = 20 * t
    with pytest.raises(ValueError, match="exactly one of distance"):
        dr.InertialRecord(t, h, a)
    with pytest.raises(ValueError, match="t must be uniformly spaced"):
        dr.InertialRecord(t ** 2, h, a, distance=d)
    with pytest.raises(ValueError, match="accel contains 1 NaN"):
        dr.InertialRecord(t, h, np.where(t == 0.5, np.nan, a), distance=d)
    with pytest.raises(ValueError, match="distance must not decrease"):
        dr.InertialRecord(t, h, a, distance=d[::-1])
    with pytest.raises(ValueError, match="speed must be >= 0"):
        dr.InertialRecord(t, h, a, speed=-d)
    with pytest.raises(ValueError, match="height must have 100 samples"):
        dr.InertialRecord(t, h[:50], a, distance=d)
    rec = dr.InertialRecord(t, h, a, distance=d)
    for kw, msg in [(dict(dx=0), "dx must be in"), (dict(cutoff=0.05), "cutoff must be longer"),
                    (dict(order=9), "order must be an integer in"),
                    (dict(min_speed=-1), "min_speed must be in"),
                    (dict(laser_range=(0.2, 0.1)), "laser_range must have h_min < h_max"),
                    (dict(laser_range=5), "laser_range must be a pair"),
                    (dict(accel_offset=[1, 2]), "accel_offset must have one value"),
                    (dict(time_cutoff=float("nan")), "time_cutoff must be finite")]:
        with pytest.raises(ValueError, match=msg):
            dr.inertial_profile(rec, **kw)
    with pytest.raises(ValueError, match="record must be a dynrough.InertialRecord"):
        dr.inertial_profile("run.csv")
    p = dr.Profile(np.zeros(100), 0.05)
    with pytest.raises(ValueError, match="candidate.dx"):
        dr.profile_agreement(p, dr.Profile(np.zeros(100), 0.1))
    with pytest.raises(ValueError, match="align on one grid"):
        dr.profile_agreement(p, dr.Profile(np.zeros(100), 0.05, x0=0.01))
    with pytest.raises(ValueError, match="band must be"):
        dr.profile_agreement(p, p, band="psd")
    with pytest.raises(ValueError, match="do not overlap"):
        dr.profile_agreement(p, dr.Profile(np.zeros(100), 0.05, x0=100.0))


def test_work_limits():
    t = np.arange(1000) / 1000.0
    rec = dr.InertialRecord(t, np.full(1000, 0.1), np.full(1000, 9.81), distance=20 * t)
    with dr.limits(max_seconds=1e-9):
        with pytest.raises(dr.WorkLimitError, match="record"):
            dr.inertial_profile(rec)
    p = dr.Profile(np.zeros(1000), 0.05)
    with dr.limits(max_seconds=1e-9):
        with pytest.raises(dr.WorkLimitError, match="max_shift"):
            dr.profile_agreement(p, p)
