//! Spatial algebra, robot models and rigid-body dynamics (being written).

pub mod model {
    //! Robot model.
    mod drive;
    pub use drive::Drive;
}
pub use model::Drive;
