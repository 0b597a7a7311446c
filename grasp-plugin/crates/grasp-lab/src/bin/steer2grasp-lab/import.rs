//! `steer2grasp-lab import-objects`: convert meshes shipped in packages into the held-out
//! real-mesh test set (maintainers; run once, the output is committed).

use std::path::PathBuf;

use clap::Args;

use grasp_lab::import_objects::{import_objects, load_manifest};

/// Arguments of `steer2grasp-lab import-objects`.
#[derive(Args)]
pub struct ImportArgs {
    /// A Python wheel (`NAME-VERSION-….whl`, read as a zip) or an extracted wheel folder
    /// (`python3 -m zipfile -e X.whl DIR`); repeat for each package the manifest names.
    #[arg(long, required = true)]
    wheel: Vec<PathBuf>,
    /// The import manifest (TOML): packages' licences and each object's source and size.
    #[arg(long, default_value = "grasp-plugin/objects/heldout.toml")]
    manifest: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "grasp-plugin/objects/heldout")]
    out: PathBuf,
}

/// Runs `steer2grasp-lab import-objects`.
pub fn exec(args: &ImportArgs) -> Result<(), String> {
    let manifest = load_manifest(&args.manifest)?;
    let report = import_objects(&manifest, &args.wheel, &args.out)?;
    for o in &report.objects {
        println!(
            "{:<14} {:>6} triangles, {:5.1} x {:5.1} x {:5.1} cm, scale {:.6}{}",
            o.name,
            o.triangles,
            100.0 * o.extent[0],
            100.0 * o.extent[1],
            100.0 * o.extent[2],
            o.scale_factor,
            if o.repairs.is_empty() {
                String::new()
            } else {
                format!(" ({})", o.repairs.join("; "))
            }
        );
    }
    for k in &report.skipped {
        println!("skipped {} ({}): {}", k.name, k.source, k.reason);
    }
    println!(
        "wrote {} objects ({} skipped) to {}",
        report.objects.len(),
        report.skipped.len(),
        args.out.display()
    );
    Ok(())
}
