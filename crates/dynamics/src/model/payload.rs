//! A payload rigidly grasped by one of the arm's bodies.
//!
//! With a rigid grasp the payload is part of its carrying body (paper eq. 4 with the grasp
//! wrench f eliminated): every algorithm uses the body's inertia plus the payload's, both in the
//! body frame ([`Payload::inertia`]).

use super::Chain;
use crate::spatial::{Inertia, Transform};
use crate::Error;
use nalgebra::Matrix3;

/// A rigid payload attached to body `body`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Payload {
    /// Index of the carrying body.
    pub body: usize,
    /// Pose of the payload's COM frame in the carrying body's frame.
    pub pose: Transform,
    /// Mass, kg.
    pub mass: f64,
    /// Rotational inertia about the COM in the payload's COM frame axes, kg·m².
    pub inertia_com: Matrix3<f64>,
}

impl Payload {
    /// The payload whose COM frame has pose `pose_in_link` in the frame of link `link` (a
    /// moving link of `chain` or one merged into a moving body).
    ///
    /// Errors: the link is not carried by a moving body of the chain (a link of the root
    /// belongs to the base; add a payload there to the base's inertia instead).
    pub fn at_link(
        chain: &Chain,
        link: &str,
        pose_in_link: Transform,
        mass: f64,
        inertia_com: Matrix3<f64>,
    ) -> Result<Payload, Error> {
        let (body, x_body_link) = chain.link_pose(link).ok_or_else(|| {
            if chain.root_link_pose(link).is_some() {
                Error::PayloadOnBase {
                    link: link.to_string(),
                }
            } else {
                Error::LinkNotInChain {
                    link: link.to_string(),
                    root: chain.root_link().to_string(),
                }
            }
        })?;
        Ok(Payload {
            body,
            pose: x_body_link * pose_in_link,
            mass,
            inertia_com,
        })
    }

    /// The payload's spatial inertia in the carrying body's frame, about its origin.
    pub fn inertia(&self) -> Inertia {
        Inertia::from_com(self.mass, nalgebra::Vector3::zeros(), self.inertia_com)
            .transform(&self.pose)
    }
}
