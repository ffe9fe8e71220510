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
    let xml = match std::fs::read_to_string(urdf) {
        Ok(xml) => xml,
        Err(e) => {
            eprintln!("cannot read '{urdf}': {e}");
            std::process::exit(1);
        }
    };
    match Chain::from_urdf_str(&xml, root, tip).and_then(|c| c.to_toml()) {
        Ok(text) => {
            let file = std::path::Path::new(urdf)
                .file_name()
                .map_or_else(|| urdf.clone(), |f| f.to_string_lossy().into_owned());
            println!(
                "# flextraj model file: the chain of {file} from link '{root}' to link '{tip}'."
            );
            println!("# Written by `cargo run -p flextraj-dynamics --example export_chain -- {file} {root} {tip}`.");
            println!("# SI units, angles in rad. Each body's frame is its link's frame; `joint.origin` is the");
            println!("# joint frame at q = 0 in the parent body's frame (or the root's); inertias are in the");
            println!("# body frame (COM and rotational inertia about the COM); `merged` lists the links fixed");
            println!("# to the body, with their poses in its frame; `collision` lists the collision shapes of");
            println!(
                "# the body's links (the URDF's <collision> elements), each in its link's frame."
            );
            println!("# Rotations are matrix rows.");
            println!();
            print!("{text}");
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
