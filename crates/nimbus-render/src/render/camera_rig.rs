//! A 3-D scene's camera over time: keyframed fields, a revolution of the azimuth, and fog.

use glam::DVec3;

use super::Fog;
use nimbus_geom::geom::camera::Camera;
use nimbus_geom::timeline::{Ease, ValueTrack};

/// A camera with every field known, and its fog, as at a keyframe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraState {
    /// The camera.
    pub camera: Camera,
    /// Distance over which a point's weight halves; `None`: no fog.
    pub fog: Option<f64>,
}

impl CameraState {
    /// The camera's fields, which interpolate as plain numbers, in the order
    /// [`CameraRig::camera_at`] reads them back.
    fn numbers(&self) -> Vec<f64> {
        let c = &self.camera;
        let t = c.target;
        vec![
            t.x,
            t.y,
            t.z,
            c.azimuth,
            c.elevation,
            c.distance,
            c.fov,
            c.width,
        ]
    }
}

/// A camera over time: its keyframed fields, a revolution of the azimuth, and the depth at which
/// fog starts.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraRig {
    /// Every field but the fog over time, as [`CameraState::numbers`].
    keys: ValueTrack,
    /// The fog over time.
    fog: FogTrack,
    /// Seconds per turn of the azimuth, if it turns.
    revolution: Option<f64>,
    /// How far in front of the target (world units) fog starts: the attractor's radius, so
    /// its nearest points have full weight.
    fog_start: f64,
}

impl CameraRig {
    /// A rig from keyframes `(time, state, ease into it)`, times strictly increasing;
    /// `revolution` seconds per turn of the azimuth; fog starting `fog_start` in front of the
    /// target.
    ///
    /// # Panics
    /// When `keys` is empty or its times do not increase (as [`ValueTrack::new`]; the scene's
    /// validation and the pipeline guarantee both).
    pub fn new(
        keys: Vec<(f64, CameraState, Ease)>,
        revolution: Option<f64>,
        fog_start: f64,
    ) -> CameraRig {
        let fog = FogTrack::new(&keys);
        let keys = keys
            .into_iter()
            .map(|(t, s, e)| (t, s.numbers(), e))
            .collect();
        CameraRig {
            keys: ValueTrack::new(keys),
            fog,
            revolution,
            fog_start,
        }
    }

    /// The camera and its fog at time `t`. Fields a smooth spline carries out of range are
    /// clamped (elevation to [-90, 90], fov to [0, 178.9], distance, width and fog above zero).
    pub fn camera_at(&self, t: f64) -> (Camera, Option<Fog>) {
        let v = self.keys.sample(t);
        let turn = self.revolution.map_or(0.0, |r| 360.0 * t / r);
        let camera = Camera {
            target: DVec3::new(v[0], v[1], v[2]),
            azimuth: v[3] + turn,
            elevation: v[4].clamp(-90.0, 90.0),
            distance: v[5].max(1e-9),
            fov: v[6].clamp(0.0, 178.9),
            width: v[7].max(1e-9),
        };
        let fog = self.fog.sample(t).map(|halving| Fog {
            // Depth is measured from the eye (perspective) or the target's plane (orthographic).
            reference: if camera.is_orthographic() {
                -self.fog_start
            } else {
                camera.distance - self.fog_start
            },
            halving: halving.max(1e-9),
        });
        (camera, fog)
    }
}

/// The fog over time. Between two keyframes with fog, its halving distance interpolates like
/// any other field (over each run of keyframes with fog, so a smooth spline's tangents use the
/// neighbours that have fog). Between fog and no fog there is no distance to interpolate
/// from, and off is not a very large distance either (interpolating from one, the fog would
/// stay invisible until the very end): there the fog's rate, 1 / halving, interpolates, off
/// being a rate of 0, so the fog thickens or thins steadily over the whole interval.
#[derive(Debug, Clone, PartialEq)]
struct FogTrack {
    times: Vec<f64>,
    /// Each keyframe's halving distance, `None` for no fog.
    fogs: Vec<Option<f64>>,
    /// Each keyframe's run of consecutive keyframes with fog (an index into `runs`).
    run_of: Vec<Option<usize>>,
    /// The halving distance over each run of two or more keyframes with fog.
    runs: Vec<ValueTrack>,
    /// The rate over every keyframe, when some have fog and some do not.
    rates: Option<ValueTrack>,
}

impl FogTrack {
    fn new(keys: &[(f64, CameraState, Ease)]) -> FogTrack {
        let times: Vec<f64> = keys.iter().map(|k| k.0).collect();
        let fogs: Vec<Option<f64>> = keys.iter().map(|k| k.1.fog).collect();
        let mut run_of = vec![None; keys.len()];
        let mut runs = Vec::new();
        let mut start = 0;
        while start < keys.len() {
            let len = fogs[start..].iter().take_while(|f| f.is_some()).count();
            if len >= 2 {
                let run = &keys[start..start + len];
                let track = run
                    .iter()
                    .map(|(t, s, e)| (*t, vec![s.fog.unwrap_or_default()], *e))
                    .collect();
                runs.push(ValueTrack::new(track));
                run_of[start..start + len].fill(Some(runs.len() - 1));
            }
            start += len.max(1);
        }
        let mixed = fogs.iter().any(Option::is_some) && fogs.iter().any(Option::is_none);
        let rates = mixed.then(|| {
            let rate = |f: Option<f64>| f.map_or(0.0, |h| 1.0 / h);
            ValueTrack::new(
                keys.iter()
                    .map(|(t, s, e)| (*t, vec![rate(s.fog)], *e))
                    .collect(),
            )
        });
        FogTrack {
            times,
            fogs,
            run_of,
            runs,
            rates,
        }
    }

    /// The halving distance at time `t`, `None` for no fog (held before the first and after
    /// the last keyframe, as every field is).
    fn sample(&self, t: f64) -> Option<f64> {
        let n = self.times.len();
        let k = self.times.partition_point(|&x| x <= t);
        if k == 0 || k == n {
            return self.fogs.get(k.saturating_sub(1)).copied().flatten();
        }
        match (self.fogs[k - 1], self.fogs[k]) {
            (None, None) => None,
            (Some(_), Some(_)) => {
                let run = self.run_of[k - 1].and_then(|r| self.runs.get(r))?;
                run.sample(t).first().copied()
            }
            _ => {
                let rate = self.rates.as_ref()?.sample(t).first().copied()?;
                // A smooth spline may dip below 0 next to a keyframe without fog: none there.
                (rate > 0.0).then(|| 1.0 / rate)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(fog: Option<f64>) -> CameraState {
        CameraState {
            camera: Camera {
                target: DVec3::ZERO,
                azimuth: 30.0,
                elevation: 20.0,
                distance: 10.0,
                fov: 35.0,
                width: 4.0,
            },
            fog,
        }
    }

    fn fog_at(keys: &[(f64, Option<f64>, Ease)], t: f64) -> Option<f64> {
        let keys = keys.iter().map(|&(t, f, e)| (t, state(f), e)).collect();
        CameraRig::new(keys, None, 1.0)
            .camera_at(t)
            .1
            .map(|f| f.halving)
    }

    fn close(fog: Option<f64>, halving: f64) -> bool {
        fog.is_some_and(|f| (f - halving).abs() < 1e-9 * halving)
    }

    #[test]
    fn fog_from_off_rolls_in_by_its_rate() {
        let keys = [(0.0, None, Ease::Linear), (4.0, Some(10.0), Ease::Linear)];
        assert_eq!(fog_at(&keys, 0.0), None);
        // Halfway, half the rate: twice the distance, visible already.
        assert!(close(fog_at(&keys, 2.0), 20.0));
        assert!(close(fog_at(&keys, 3.0), 1.0 / 0.075));
        assert_eq!(fog_at(&keys, 4.0), Some(10.0));
        assert_eq!(fog_at(&keys, 9.0), Some(10.0));
        // And back out.
        let keys = [(0.0, Some(10.0), Ease::Linear), (4.0, None, Ease::Linear)];
        assert!(close(fog_at(&keys, 2.0), 20.0));
        assert_eq!(fog_at(&keys, 4.0), None);
        // A step holds the previous keyframe's fog until the next.
        let keys = [(0.0, None, Ease::Linear), (4.0, Some(10.0), Ease::Step)];
        assert_eq!(fog_at(&keys, 3.9), None);
        assert_eq!(fog_at(&keys, 4.0), Some(10.0));
    }

    #[test]
    fn fog_between_two_distances_interpolates_the_distance() {
        let keys = [
            (0.0, Some(2.0), Ease::Linear),
            (1.0, Some(6.0), Ease::Linear),
            (2.0, None, Ease::Linear),
            (3.0, None, Ease::Linear),
        ];
        assert_eq!(fog_at(&keys, 0.25), Some(3.0));
        assert_eq!(fog_at(&keys, 2.5), None);
        // Smooth keyframes all with fog: the spline of a plain field, untouched by the rest.
        let smooth = [
            (0.0, Some(2.0), Ease::Linear),
            (1.0, Some(6.0), Ease::Smooth),
            (2.0, Some(3.0), Ease::Smooth),
        ];
        let plain = ValueTrack::new(
            smooth
                .iter()
                .map(|&(t, f, e)| (t, vec![f.unwrap_or_default()], e))
                .collect(),
        );
        for t in [0.3, 1.2, 1.7] {
            assert_eq!(fog_at(&smooth, t), Some(plain.sample(t)[0]));
        }
    }
}
