"""scripts/wid_outages.py on hand-built inputs: the antenna lever-arm fit
(kinematics of its header comment), the outlier rejection, the outage schedule."""
import math
import os
import sys
import unittest

import numpy as np

ROOT = os.environ.get("WHEELINS_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import wid_outages  # noqa: E402


def synthetic(lever, heading_offset=math.radians(6.0), drift=math.radians(0.01), scale=0.003,
              course_jumps=()):
    """A wheel centre driving curves (v frame: x forward, y right; yaw rate
    omega = dpsi/dt), its antenna at `lever` in v. Returns the truth table
    (antenna at 5 Hz, velocity by central differences, columns as truth.txt)
    and a dead-reckoning vehicle.txt table at 120 Hz whose heading is off by
    heading_offset + drift t and whose speed is (1 - scale) V."""
    t = np.arange(0.0, 120.0, 1.0 / 1200.0)
    speed = 5.0 + 2.0 * np.sin(2 * np.pi * t / 40.0)
    omega = 0.25 * np.sin(2 * np.pi * t / 17.0) + 0.1 * np.sin(2 * np.pi * t / 7.0)
    dt = t[1] - t[0]
    psi = np.cumsum(omega) * dt
    pn = np.cumsum(speed * np.cos(psi)) * dt
    pe = np.cumsum(speed * np.sin(psi)) * dt
    lx, ly = lever
    an = pn + np.cos(psi) * lx - np.sin(psi) * ly
    ae = pe + np.sin(psi) * lx + np.cos(psi) * ly
    k = np.arange(0, len(t), 240)  # 5 Hz
    tt, tn, te = t[k], an[k], ae[k]
    vn, ve = np.gradient(tn, tt), np.gradient(te, tt)
    for i, jump in course_jumps:  # a fix moved sideways: a course jump at its neighbours
        te[i] += jump
        ve[i - 1] += jump / 0.4
        ve[i + 1] -= jump / 0.4
    truth = np.zeros((len(k), 17))
    truth[:, 0], truth[:, 1], truth[:, 2], truth[:, 4], truth[:, 5] = tt, tn, te, vn, ve
    d = np.arange(0, len(t), 10)  # 120 Hz
    psi_dr = psi[d] + heading_offset + drift * t[d]
    s = 1.0 - scale
    dn = np.cumsum(s * speed[d] * np.cos(psi_dr)) * dt * 10
    de = np.cumsum(s * speed[d] * np.sin(psi_dr)) * dt * 10
    dr = np.zeros((len(d), 10))
    dr[:, 0], dr[:, 1], dr[:, 2] = t[d], dn, de
    dr[:, 4], dr[:, 5] = s * speed[d] * np.cos(psi_dr), s * speed[d] * np.sin(psi_dr)
    dr[:, 9] = np.degrees(np.arctan2(np.sin(psi_dr), np.cos(psi_dr)))
    return truth, dr


class LeverArm(unittest.TestCase):
    def test_recovers_the_lever_arm_and_the_heading_offset(self):
        for lever in [(0.55, -0.6), (-0.3, 0.9), (0.0, 0.0)]:
            truth, dr = synthetic(lever)
            la = wid_outages.lever_arm(truth, dr, [], 2.0)
            self.assertLess(abs(la["lx"] - lever[0]), 0.03, la)
            self.assertLess(abs(la["ly"] - lever[1]), 0.03, la)
            self.assertLess(abs(la["heading_offset_deg"] + 6.0), 0.2, la)
            self.assertLess(abs(la["scale"] - 0.003 / 0.997), 1e-3, la)

    def test_epochs_inside_outages_are_not_used(self):
        truth, dr = synthetic((0.5, -0.7))
        all_epochs = wid_outages.lever_arm(truth, dr, [], 2.0)["epochs"]
        cut = wid_outages.lever_arm(truth, dr, [(20.0, 45.0), (70.0, 95.0)], 2.0)["epochs"]
        self.assertEqual(all_epochs - cut, 2 * 25 * 5)

    def test_course_jumps_are_rejected(self):
        jumps = [(i, 1.0) for i in range(50, 550, 37)]
        truth, dr = synthetic((0.5, -0.7), course_jumps=jumps)
        la = wid_outages.lever_arm(truth, dr, [], 2.0)
        self.assertGreaterEqual(la["course_outliers"], len(jumps))
        self.assertLess(abs(la["lx"] - 0.5), 0.05, la)


class Schedule(unittest.TestCase):
    def test_only_whole_outages_after_the_standstill(self):
        class Args:
            length, period, first = 25.0, 50.0, 10.0
        cfg = {"imu": {"start_time": 0.3, "end_time": 133.6}, "initial": {"static_duration": 14.25}}
        a = wid_outages.schedule(cfg, Args, "A")
        b = wid_outages.schedule(cfg, Args, "B")
        self.assertEqual(a["first"], 24.25)
        self.assertEqual(b["first"], 49.25)
        for s in (a, b):
            iv = wid_outages.intervals(s, 0.3)
            self.assertLessEqual(iv[-1][1], 133.6 - wid_outages.END_MARGIN)
            self.assertGreater(iv[-1][1] + s["period"], 133.6 - wid_outages.END_MARGIN)
        self.assertEqual((a["count"], b["count"]), (2, 2))


if __name__ == "__main__":
    unittest.main()
