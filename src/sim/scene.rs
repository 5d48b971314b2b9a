//! The rapier2d scene (bodies, colliders, the step): the only file that touches rapier (f32 types stay in here).

use rapier2d::prelude::*;

use crate::collision::ObstacleIndex;
use crate::footprint::Footprint;
use crate::geom::Point;
use crate::map::Rect;
use crate::robot::Robot;
use crate::track::{Command, Plant, State};

/// The robot's pose and velocity as read back from the body.
pub type BodyState = State;

/// Contact points up to this distance count as touching, metres. Rapier's speculative
/// contacts stop a body pushed into a wall at about +1e-7 m rather than at 0, so a strict
/// `dist <= 0` would miss resting contact; 0.1 mm is far below the 0.02 m prediction
/// distance, whose near-misses must not count.
pub const CONTACT_TOLERANCE: f32 = 1e-4;

/// Obstacle colliders plus one dynamic robot body.
pub struct PhysicsScene {
    world: PhysicsWorld,
    robot_body: RigidBodyHandle,
    robot_collider: ColliderHandle,
    robot: Robot,
    index: ObstacleIndex,
    /// The body's linear velocity one period before (zero at the start), f64.
    previous_velocity: crate::geom::Vector,
}

fn v2(x: f64, y: f64) -> Vector {
    Vector::new(x as f32, y as f32)
}

/// The rapier collider of a footprint, about the body's origin (the rotation centre).
fn collider(footprint: &Footprint) -> ColliderBuilder {
    match footprint {
        Footprint::Rectangle { length, width } => {
            ColliderBuilder::cuboid((length / 2.0) as f32, (width / 2.0) as f32)
        }
        Footprint::Polygon(v) => centred(ColliderBuilder::new(convex_shape(v, footprint))),
        // The same convex parts the exact clearance measures, one compound body.
        Footprint::Compound(c) => centred(ColliderBuilder::compound(
            c.parts()
                .iter()
                .map(|p| (Pose::IDENTITY, convex_shape(p, footprint)))
                .collect(),
        )),
        Footprint::Circle { radius } => ColliderBuilder::ball(*radius as f32),
    }
}

/// A checked convex polygon as a rapier shape. It always makes one; the hull is a
/// fallback rapier's own tolerance can need for nearly straight corners.
fn convex_shape(v: &[Point], footprint: &Footprint) -> SharedShape {
    let pts: Vec<_> = v.iter().map(|p| v2(p.x, p.y)).collect();
    SharedShape::convex_polyline(pts.clone())
        .or_else(|| SharedShape::convex_hull(&pts))
        .unwrap_or_else(|| SharedShape::ball(footprint.circumscribed_radius() as f32))
}

/// The collider with its mass centred on the rotation centre (the body's origin), with
/// the same mass and the inertia about that point. Rapier's velocities are those of the
/// centre of mass and it turns the body about it, while the controller commands the
/// rotation centre's twist, as a base's drive does for `base_link`: with the mass at the
/// shape's centroid an off-centre base turning in place would wander (1.8 mm in 2 s at
/// 2 rad/s for a centroid 0.1 m ahead, measured) and the verdict's prediction would not be
/// what physics drives. A centred shape (the rectangle, the circle) is left as it was.
fn centred(builder: ColliderBuilder) -> ColliderBuilder {
    let mp = builder.build().mass_properties();
    if mp.local_com == Vector::ZERO {
        return builder;
    }
    let m = mp.mass();
    let inertia = mp.principal_inertia() + m * mp.local_com.length_squared();
    builder.mass_properties(MassProperties::new(Vector::ZERO, m, inertia))
}

impl PhysicsScene {
    /// Builds the scene: fixed colliders for `obstacles`, and the robot at the given pose.
    pub fn new(obstacles: Vec<Rect>, robot: &Robot, start: Point, theta: f64, dt: f64) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = dt as f32;
        // Contact data must be fresh every step, or contact counts go stale.
        world.integration_parameters.contact_recycling = false;
        let (mut lo, mut hi) = (
            Point::new(f64::MAX, f64::MAX),
            Point::new(f64::MIN, f64::MIN),
        );
        for r in &obstacles {
            let c = v2((r.min.x + r.max.x) / 2.0, (r.min.y + r.max.y) / 2.0);
            let (hx, hy) = ((r.max.x - r.min.x) / 2.0, (r.max.y - r.min.y) / 2.0);
            world.insert_collider(
                ColliderBuilder::cuboid(hx as f32, hy as f32).translation(c),
                None,
            );
            lo = Point::new(lo.x.min(r.min.x), lo.y.min(r.min.y));
            hi = Point::new(hi.x.max(r.max.x), hi.y.max(r.max.y));
        }
        let body = RigidBodyBuilder::dynamic()
            .translation(v2(start.x, start.y))
            .rotation(theta as f32)
            .ccd_enabled(true)
            .can_sleep(false);
        let (robot_body, robot_collider) = world.insert(body, collider(&robot.footprint));
        PhysicsScene {
            world,
            robot_body,
            robot_collider,
            robot: robot.clone(),
            index: ObstacleIndex::build(obstacles),
            previous_velocity: crate::geom::Vector::zeros(),
        }
    }

    /// Number of obstacle colliders.
    pub fn obstacle_count(&self) -> usize {
        self.index.rects().len()
    }

    /// Current pose and velocity of the robot.
    pub fn state(&self) -> BodyState {
        let b = &self.world.bodies[self.robot_body];
        let t = b.translation();
        let v = b.linvel();
        BodyState {
            position: Point::new(t.x as f64, t.y as f64),
            theta: b.rotation().angle() as f64,
            velocity: crate::geom::Vector::new(v.x as f64, v.y as f64),
            omega: b.angvel() as f64,
            previous_velocity: self.previous_velocity,
        }
    }

    /// Applies a world-frame velocity command and advances one step.
    pub fn step(&mut self, vx: f64, vy: f64, omega: f64) {
        let b = &mut self.world.bodies[self.robot_body];
        let v = b.linvel();
        self.previous_velocity = crate::geom::Vector::new(v.x as f64, v.y as f64);
        b.set_linvel(v2(vx, vy), true);
        b.set_angvel(omega as f32, true);
        self.world.step();
    }

    /// Runs the narrow phase on the current poses without advancing time.
    pub fn refresh_contacts(&mut self) {
        self.world.detect_collisions(&(), &());
    }

    /// Whether the robot touches an obstacle: some contact point of the narrow phase's
    /// manifolds at distance ≤ 0 (within [`CONTACT_TOLERANCE`]); predicted contacts at
    /// positive distance do not count, nor do the seams between merged rectangles.
    pub fn in_contact(&self) -> bool {
        self.world
            .narrow_phase
            .contact_pairs_with(self.robot_collider)
            .any(|pair| {
                pair.manifolds()
                    .iter()
                    .any(|m| m.points.iter().any(|p| p.dist <= CONTACT_TOLERANCE))
            })
    }

    /// Exact signed distance from the robot's footprint (at the body's pose) to the
    /// nearest obstacle rectangle, metres; negative is penetration depth.
    pub fn clearance(&self) -> f64 {
        let st = self.state();
        self.index.clearance(
            &self
                .robot
                .footprint
                .place(st.position.x, st.position.y, st.theta),
        )
    }
}

impl Plant for PhysicsScene {
    fn state(&self) -> State {
        PhysicsScene::state(self)
    }

    fn step(&mut self, cmd: &Command) {
        PhysicsScene::step(self, cmd.velocity.x, cmd.velocity.y, cmd.omega);
    }
}
