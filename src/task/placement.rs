//! Where a task stands in the world and at what size: a scenario's `[placement]` table. A task
//! file is written in the task's own frame and units; placing it maps every point of it into the
//! world (`at_m + scale * p`) and every length of it (sizes, offsets, spreads, margins) by
//! `scale`. Joint angles, times, colours, densities and the sensors are not placed.

use super::schema::{TaskDef, Vary};
use serde::{Deserialize, Serialize};

/// A scenario's `[placement]`: the task frame's origin in the world and the task's scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Placement {
    /// Where the task frame's origin stands in the world (m, default [0, 0, 0]).
    pub at_m: [f64; 3],
    /// The factor every length of the task is multiplied by (default 1).
    pub scale: f64,
}

impl Default for Placement {
    fn default() -> Self {
        Self {
            at_m: [0.0; 3],
            scale: 1.0,
        }
    }
}

impl Placement {
    /// Whether it leaves every value as written (the placement of the shipped HOAP-2 scenarios,
    /// whose world frame the shipped tasks are written in).
    pub fn is_identity(&self) -> bool {
        *self == Self::default()
    }

    /// A length (m) of the task, at the task's scale.
    pub fn length(&self, v: f64) -> f64 {
        if self.is_identity() {
            v
        } else {
            self.scale * v
        }
    }

    /// A vector of lengths (an offset, a size).
    pub fn lengths<const N: usize>(&self, v: [f64; N]) -> [f64; N] {
        v.map(|c| self.length(c))
    }

    /// A point [x, y] of the task frame's floor in the world.
    pub fn point2(&self, p: [f64; 2]) -> [f64; 2] {
        [self.coord(0, p[0]), self.coord(1, p[1])]
    }

    /// A point [x, y, z] of the task frame in the world.
    pub fn point3(&self, p: [f64; 3]) -> [f64; 3] {
        [
            self.coord(0, p[0]),
            self.coord(1, p[1]),
            self.coord(2, p[2]),
        ]
    }

    /// Coordinate `axis` of a task point in the world.
    pub fn coord(&self, axis: usize, v: f64) -> f64 {
        if self.is_identity() {
            v
        } else {
            self.at_m[axis] + self.scale * v
        }
    }

    /// The task description placed in the world: every point and length mapped, the rest kept.
    pub fn place(&self, def: &TaskDef) -> TaskDef {
        let mut t = def.clone();
        if self.is_identity() {
            return t;
        }
        for o in &mut t.objects {
            o.size = o.size.map(|s| self.lengths(s));
            o.radius = o.radius.map(|r| self.length(r));
            o.height = o.height.map(|h| self.length(h));
            o.at = match o.relative_to {
                super::PlaceFrame::World => self.point2(o.at),
                super::PlaceFrame::Goal => self.lengths(o.at),
            };
            o.top_m = o.top_m.map(|z| self.coord(2, z));
        }
        t.goal.at = t.goal.at.map(|p| self.point2(p));
        if t.context.vary == Vary::Goal {
            t.context.spread = self.length(t.context.spread);
            t.context.map.range = t
                .context
                .map
                .range
                .map(|[a, b]| [a.map(|v| self.coord(0, v)), b.map(|v| self.coord(1, v))]);
        }
        t.context.map.margin_m = self.length(t.context.map.margin_m);
        t.teacher.start_min_m = self.point3(t.teacher.start_min_m);
        t.teacher.start_max_m = self.point3(t.teacher.start_max_m);
        t.grip.approach_offset_m = self.lengths(t.grip.approach_offset_m);
        for p in &mut t.phases {
            for pt in [&mut p.from, &mut p.to].into_iter().flatten() {
                pt.offset = match pt.frame {
                    super::PointFrame::World => self.point3(pt.offset),
                    _ => self.lengths(pt.offset),
                };
            }
            p.raise_m = self.lengths(p.raise_m);
        }
        t.display.map_origin = t.display.map_origin.map(|o| self.point3(o));
        t.display.map_axes = t.display.map_axes.map(|a| a.map(|v| self.lengths(v)));
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn chess() -> TaskDef {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/tasks/chess.toml");
        TaskDef::from_file(&dir).unwrap()
    }

    #[test]
    fn the_identity_keeps_every_value_to_the_bit() {
        let t = chess();
        assert_eq!(Placement::default().place(&t), t);
    }

    #[test]
    fn a_placement_maps_points_and_scales_lengths() {
        let t = chess();
        let p = Placement {
            at_m: [0.1, -0.2, 0.05],
            scale: 2.0,
        };
        let placed = p.place(&t);
        let table = &placed.objects[0];
        assert_eq!(table.at, [0.1 + 2.0 * 0.195, -0.2 + 2.0 * -0.05]);
        assert_eq!(table.top_m, Some(0.05 + 2.0 * 0.28));
        assert_eq!(table.size, Some([0.64, 0.88, 0.04]));
        // Placed relative to the goal: scaled, not moved.
        let queen = placed.objects.iter().find(|o| o.name == "queen").unwrap();
        assert_eq!(queen.at, [-0.1, 0.0]);
        assert_eq!(queen.radius, Some(0.016));
        assert_eq!(
            placed.goal.at,
            Some([0.1 + 2.0 * 0.171, -0.2 + 2.0 * -0.10])
        );
        assert_eq!(placed.context.spread, 0.05);
        assert_eq!(placed.grip.approach_offset_m, [0.0, 0.0, 0.06]);
        // Densities, durations and colours are not lengths.
        assert_eq!(queen.density_kg_m3, 1200.0);
        assert_eq!(placed.phases[0].duration_s, t.phases[0].duration_s);
    }
}
