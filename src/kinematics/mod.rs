//! Kinematics of the family: the core's ([`pardyn_core::kinematics`]: eq. 4 and 9, inverse
//! kinematics, J_C and J_E and their rates, forward kinematics from a guess) and every assembly
//! mode ([`assembly`]: Study-coordinate quadrics, homotopy, α-test), which needs the standard
//! library.

pub use pardyn_core::kinematics::*;

pub mod assembly;
