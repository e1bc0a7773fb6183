//! The quality suite's perception check on its own: `cargo run --release -p quality --example
//! perception -- [SCENES]` (default 200 random scenes from seed 10,000).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut options = quality::Options::quick(quality::default_root());
    if let Some(n) = std::env::args().nth(1) {
        options.random_scenes = n.parse()?;
    }
    let check = quality::perception_check(&options)?;
    println!("{}: {} ({})", check.name, check.figure, check.status.word());
    Ok(())
}
