//! The in-flight monitors that read the known world: a beam that stays silent where a
//! wall must be seen, and the geofence ahead of the vehicle.

use crate::config::FlightConfig;
use trinav_core::{Pose2, RangeReading, Vec2};
use trinav_sim::{RangeSensor, RayCaster, Scenario, World};

/// A beam that has read no return for `beam_fault_after_s` while the known static world
/// puts a surface well inside max range along it.
pub(crate) fn beam_fault(
    statics: &World,
    sc: &Scenario,
    cfg: &FlightConfig,
    pose: Pose2,
    readings: &[RangeReading; 3],
    now: f64,
    since: &mut [Option<f64>; 3],
) -> Option<usize> {
    let c = sc.sensors.max_range;
    for (i, beam) in sc.sensors.beams.iter().enumerate().take(3) {
        let (o, d) = RangeSensor::beam_ray(&pose, beam);
        let expected = statics.cast(o, d, c);
        let suspicious = readings[i].is_none() && expected.is_some_and(|e| e < c - cfg.beam_fault_margin_m);
        if suspicious {
            let s = *since[i].get_or_insert(now);
            if now - s >= cfg.beam_fault_after_s {
                return Some(i);
            }
        } else {
            since[i] = None;
        }
    }
    None
}

/// Distance to the edge of the position predicted `geofence_lookahead_s` ahead, when it is
/// below the margin.
pub(crate) fn geofence(sc: &Scenario, cfg: &FlightConfig, pose: Pose2) -> Option<f64> {
    let w = &sc.workspace;
    let ahead = pose.position() + Vec2::from_angle(pose.yaw) * (sc.vehicle.speed * cfg.geofence_lookahead_s);
    let edge = |p: Vec2| (p.x - w.x_min).min(w.x_max - p.x).min(p.y - w.y_min).min(w.y_max - p.y);
    let m = edge(pose.position()).min(edge(ahead));
    (m < cfg.geofence_margin_m).then_some(m)
}
