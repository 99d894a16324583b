//! Collision check of a swept path: the tool (a capsule from the flange to the TCP) and the held
//! part against the cell's obstacles and the parts standing in it, with parry.
//!
//! Cost grows with the path, not with the path times the cell: every place a solid occupies during
//! the plan (an obstacle for the whole plan, a part at its pick pose until it is picked and at its
//! target from its release on) is one leaf of a parry [`Bvh`] that carries the run of segments it
//! stands there. A sample asks the tree for the leaves whose boxes meet the moving solids' boxes
//! and runs the exact test only on those standing there at that segment — the verdict of testing
//! every solid, since two solids can only intersect where their boxes do. Shapes are built once;
//! nothing is allocated per sample; samples are checked as the trajectory yields them.

use std::ops::Range;

use nalgebra::{Translation3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose as PPose, Rotation, Vector};
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use parry3d::query::intersection_test;
use parry3d::shape::{Capsule, Cuboid, Cylinder, Shape as PShape};

use crate::robot::Pose;
use crate::spec::Shape;
use crate::trajectory::TrajPoint;
use crate::CadError;

/// Each side of a solid is moved in by this much, so that resting contact (a part on the table,
/// the suction lip on a part) does not count as a collision (m).
pub const SHRINK_M: f64 = 0.002;

/// A tree query's boxes are widened by this much (m): exact tests that report contact a hair
/// outside the shapes' boxes are still run.
const QUERY_MARGIN_M: f64 = 1e-3;

/// A solid placed in the cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    /// Part name.
    pub name: String,
    /// Shape.
    pub shape: Shape,
    /// Pose of its bottom centre.
    pub pose: Pose,
}

/// Where part `part` stands (its bottom centre at `pose`) over the segments `segments`.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Index into [`CellSolids::parts`].
    pub part: usize,
    /// Bottom centre.
    pub pose: Pose,
    /// The segments during which it stands there.
    pub segments: Range<usize>,
}

/// What moves with the flange.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tool {
    /// Flange to TCP distance (m).
    pub length_m: f64,
    /// Tool radius (m).
    pub radius_m: f64,
}

/// The cell as the collision check sees it: the tool, the fixed obstacles, the parts that are
/// moved, and where each part stands when.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSolids {
    /// The tool.
    pub tool: Tool,
    /// Fixed for the whole plan.
    pub obstacles: Vec<Solid>,
    /// The parts that are picked (their `pose` is where they start).
    pub parts: Vec<Solid>,
    /// Where each part stands, by runs of segments; a part in no placement for a segment is carried.
    pub placements: Vec<Placement>,
}

fn to_parry(p: &Pose) -> PPose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    PPose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize(),
    )
}

/// The solid of `shape` (shrunk by `shrink_m` on every side) and the pose of its centre when its
/// bottom centre is at `bottom`; `None` for a frame.
fn solid(shape: &Shape, bottom: &Pose, shrink_m: f64) -> Option<(Box<dyn PShape>, PPose)> {
    let (sh, centre) = local_solid(shape, shrink_m)?;
    Some((sh, to_parry(&(bottom * centre))))
}

/// The shrunk solid and where its centre lies in the part frame (bottom centre, Z up).
fn local_solid(shape: &Shape, shrink_m: f64) -> Option<(Box<dyn PShape>, Pose)> {
    let lift = |h: f64| Pose::translation(0.0, 0.0, 0.5 * h);
    match *shape {
        Shape::Box { size_m } => {
            let he = Vector::new(
                (0.5 * size_m[0] - shrink_m).max(1e-4),
                (0.5 * size_m[1] - shrink_m).max(1e-4),
                (0.5 * size_m[2] - shrink_m).max(1e-4),
            );
            Some((Box::new(Cuboid::new(he)), lift(size_m[2])))
        }
        Shape::Cylinder { radius_m, height_m } => {
            // parry cylinders stand along Y
            let p = lift(height_m)
                * Pose::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(
                        &Vector3::x_axis(),
                        std::f64::consts::FRAC_PI_2,
                    ),
                );
            Some((
                Box::new(Cylinder::new(
                    (0.5 * height_m - shrink_m).max(1e-4),
                    (radius_m - shrink_m).max(1e-4),
                )),
                p,
            ))
        }
        Shape::Frame => None,
    }
}

/// The tool capsule in the TCP frame: from the flange down to 5 mm short of the TCP (the suction
/// lip touches parts).
fn tool_capsule(tool: &Tool) -> Capsule {
    let a = Vector::new(0.0, 0.0, -tool.length_m);
    let b = Vector::new(0.0, 0.0, -0.005 - tool.radius_m);
    Capsule::new(a, b, tool.radius_m)
}

/// Where a held part's bottom centre is for the TCP at `tcp`: it hangs under the TCP, its top at
/// the TCP, its axis along −TCP Z.
fn held_bottom(tcp: &Pose, shape: &Shape) -> Pose {
    let flip = tcp
        * Pose::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        );
    flip * Pose::translation(0.0, 0.0, -shape.height())
}

/// One fixed solid where it stands: a leaf of the tree.
struct Leaf {
    shape: Box<dyn PShape>,
    pose: PPose,
    segments: Range<usize>,
    /// Order in which the dense check met it: obstacles first, then parts, each by index.
    order: usize,
    name: String,
}

/// The built scene: the tree of every place a solid occupies and the moving shapes.
pub struct Scene {
    leaves: Vec<Leaf>,
    bvh: Bvh,
    tool: Capsule,
    /// Per part: its shrunk solid and where its centre is in the TCP frame while it is carried.
    held: Vec<Option<(Box<dyn PShape>, Pose)>>,
    part_names: Vec<String>,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("leaves", &self.leaves.len())
            .field("parts", &self.held.len())
            .finish_non_exhaustive()
    }
}

/// A collision found at one sample.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Hit {
    /// `tool` or `held <part>`.
    pub moving: String,
    /// The fixed solid.
    pub obstacle: String,
}

impl Scene {
    /// Builds the tree.
    pub fn new(cell: &CellSolids) -> Scene {
        let mut leaves = Vec::new();
        for (i, o) in cell.obstacles.iter().enumerate() {
            if let Some((shape, pose)) = solid(&o.shape, &o.pose, SHRINK_M) {
                leaves.push(Leaf {
                    shape,
                    pose,
                    segments: 0..usize::MAX,
                    order: i,
                    name: o.name.clone(),
                });
            }
        }
        for p in &cell.placements {
            let part = &cell.parts[p.part];
            if let Some((shape, pose)) = solid(&part.shape, &p.pose, SHRINK_M) {
                leaves.push(Leaf {
                    shape,
                    pose,
                    segments: p.segments.clone(),
                    order: cell.obstacles.len() + p.part,
                    name: part.name.clone(),
                });
            }
        }
        let boxes: Vec<Aabb> = leaves
            .iter()
            .map(|l| l.shape.compute_aabb(&l.pose))
            .collect();
        Scene {
            bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes),
            leaves,
            tool: tool_capsule(&cell.tool),
            held: cell
                .parts
                .iter()
                .map(|p| {
                    let (shape, centre) = local_solid(&p.shape, SHRINK_M)?;
                    Some((shape, held_bottom(&Pose::identity(), &p.shape) * centre))
                })
                .collect(),
            part_names: cell
                .parts
                .iter()
                .map(|p| format!("held {}", p.name))
                .collect(),
        }
    }

    /// The fixed solid, standing at segment `segment`, that `shape` at `pose` meets first in the
    /// dense check's order.
    fn first_hit(&self, shape: &dyn PShape, pose: &PPose, segment: usize) -> Option<&Leaf> {
        let query = shape.compute_aabb(pose).loosened(QUERY_MARGIN_M);
        self.bvh
            .intersect_aabb(&query)
            .filter_map(|i| self.leaves.get(i as usize))
            .filter(|l| l.segments.contains(&segment))
            .filter(|l| {
                intersection_test(pose, shape, &l.pose, l.shape.as_ref())
                    .is_ok_and(|r| r.intersecting)
            })
            .min_by_key(|l| l.order)
    }

    /// The first collision at sample `s` while part `held` (index into the parts) is carried:
    /// the tool before the held part, obstacles before parts.
    pub fn check_sample(&self, s: &TrajPoint, held: Option<usize>) -> Option<Hit> {
        let tcp = to_parry(&s.tcp);
        if let Some(l) = self.first_hit(&self.tool, &tcp, s.segment) {
            return Some(Hit {
                moving: "tool".into(),
                obstacle: l.name.clone(),
            });
        }
        let h = held?;
        let (shape, centre) = self.held.get(h)?.as_ref()?;
        let pose = to_parry(&(s.tcp * centre));
        self.first_hit(shape.as_ref(), &pose, s.segment)
            .map(|l| Hit {
                moving: self.part_names[h].clone(),
                obstacle: l.name.clone(),
            })
    }
}

/// Checks the samples `samples` yields against `cell`; `held` gives the part carried during each
/// segment and `labels` each segment's label. Returns the first collision, or the first error
/// the samples gave.
pub fn check(
    samples: impl Iterator<Item = Result<TrajPoint, CadError>>,
    labels: &[String],
    held: &[Option<usize>],
    cell: &CellSolids,
) -> Result<(), CadError> {
    let scene = Scene::new(cell);
    for s in samples {
        let s = s?;
        let carried = held.get(s.segment).copied().flatten();
        if let Some(hit) = scene.check_sample(&s, carried) {
            return Err(CadError::Collision {
                segment: s.segment,
                label: labels.get(s.segment).cloned().unwrap_or_default(),
                time_s: s.t_s,
                moving: hit.moving,
                obstacle: hit.obstacle,
            });
        }
    }
    Ok(())
}
