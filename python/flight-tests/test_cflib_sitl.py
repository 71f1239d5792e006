"""cflib, Bitcraze's own client, talks to `trinav sitl`: connection (protocol version,
log and parameter TOCs, every parameter value), a log block of range.front and the state
estimate, hover setpoints that move the simulated vehicle, and the stop setpoint."""

import threading
import time

import cflib.crtp
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.log import LogConfig
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie


def test_cflib_connects_logs_and_flies(sitl_uri):
    cflib.crtp.init_drivers()
    latest = {}
    lock = threading.Lock()

    def on_data(_timestamp, data, _conf):
        with lock:
            latest.update(data)

    with SyncCrazyflie(sitl_uri, cf=Crazyflie(rw_cache=None)) as scf:
        cf = scf.cf
        assert cf.platform.get_protocol_version() >= 12
        toc = cf.log.toc.toc
        assert {"front", "left", "right"} <= set(toc["range"])
        assert {"x", "y", "z", "yaw"} <= set(toc["stateEstimate"])
        assert cf.param.get_value("deck.bcMultiranger") == "1"
        assert cf.param.get_value("deck.bcFlow2") == "1"

        conf = LogConfig(name="nav", period_in_ms=100)
        for name, kind in [("range.front", "uint16_t"), ("stateEstimate.x", "float"), ("stateEstimate.z", "float")]:
            conf.add_variable(name, kind)
        cf.log.add_config(conf)
        conf.data_received_cb.add_callback(on_data)
        conf.start()

        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and "range.front" not in latest:
            time.sleep(0.05)
        with lock:
            front0 = latest["range.front"]
            x0 = latest["stateEstimate.x"]
        # lab-empty: the vehicle faces the far wall 1.7 m away (inner face at x = 2.0).
        assert 1600 < front0 < 1800, front0

        # Climb, then fly forward: the estimate and the front range must follow.
        for i in range(50):
            cf.commander.send_hover_setpoint(0.3 if i >= 20 else 0.0, 0.0, 0.0, 0.3)
            time.sleep(0.1)
        time.sleep(0.2)
        with lock:
            z1, x1, front1 = latest["stateEstimate.z"], latest["stateEstimate.x"], latest["range.front"]
        assert z1 > 0.2, z1
        assert x1 > x0 + 0.4, (x0, x1)
        assert front1 < front0 - 400, (front0, front1)

        cf.commander.send_stop_setpoint()
        conf.stop()
