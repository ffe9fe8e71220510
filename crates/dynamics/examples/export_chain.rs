//! Writes the project's TOML model file for the chain of a URDF between two links.
//!
//! ```text
//! cargo run -p flextraj-dynamics --example export_chain -- URDF ROOT TIP > chain.toml
//! ```
//!
//! The built-in case study's `models/baxter_left_arm.toml` is written this way from the Baxter
//! URDF with ROOT = left_arm_mount and TIP = left_hand.

use flextraj_dynamics::Chain;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [urdf, root, tip] = args.as_slice() else {
        eprintln!("usage: export_chain URDF ROOT TIP > chain.toml");
        std::process::exit(2);
    };
    match Chain::from_urdf_file(urdf, root, tip).and_then(|c| c.to_toml()) {
        Ok(text) => print!("{text}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
