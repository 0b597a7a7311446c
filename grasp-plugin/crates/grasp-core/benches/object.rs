//! Object library costs: building meshes, full-surface sampling and partial views (BVH ray
//! casts, with brute force for comparison), on a 48-segment mug and a 96x48 sphere.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::object::*;
use nalgebra::Point3;
use rand::SeedableRng;
use rand::rngs::StdRng;

fn bench(c: &mut Criterion) {
    let mug = random_single_arm(Some(SingleArmKind::Mug), &mut StdRng::seed_from_u64(1));
    let sphere = ObjectSpec::Sphere(SphereParams {
        radius: 0.05,
        segments: 96,
        rings: 48,
    });
    c.bench_function("mesh/mug", |b| b.iter(|| black_box(&mug).mesh().unwrap()));
    for (name, spec) in [("mug", &mug), ("sphere96x48", &sphere)] {
        let o = Object::from_spec(spec, DEFAULT_DENSITY).unwrap();
        let opts = SampleOptions::new(2048);
        c.bench_function(&format!("surface_2048/{name}"), |b| {
            let mut rng = StdRng::seed_from_u64(0);
            b.iter(|| o.sample_surface(&opts, &mut rng).unwrap())
        });
        let cam = [Point3::new(0.4, 0.3, 0.3)];
        c.bench_function(&format!("partial_2048/{name}"), |b| {
            let mut rng = StdRng::seed_from_u64(0);
            b.iter(|| o.sample_partial_view(&cam, &opts, &mut rng).unwrap())
        });
        c.bench_function(&format!("occluder_build/{name}"), |b| {
            b.iter(|| Occluder::new(o.mesh()).unwrap())
        });
        c.bench_function(&format!("sampler_build/{name}"), |b| {
            b.iter(|| SurfaceSampler::new(o.mesh()).unwrap())
        });
        // 2048 occlusion queries, BVH vs brute force, towards surface points.
        let occ = Occluder::new(o.mesh()).unwrap();
        let pts = o
            .sample_surface(&opts, &mut StdRng::seed_from_u64(1))
            .unwrap();
        c.bench_function(&format!("rays_2048_bvh/{name}"), |b| {
            b.iter(|| {
                pts.points()
                    .iter()
                    .filter(|p| occ.segment_blocked(&cam[0], p, None))
                    .count()
            })
        });
        c.bench_function(&format!("rays_2048_brute/{name}"), |b| {
            b.iter(|| {
                pts.points()
                    .iter()
                    .filter(|p| occ.segment_blocked_brute_force(&cam[0], p, None))
                    .count()
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(1)).warm_up_time(std::time::Duration::from_millis(300));
    targets = bench
}
criterion_main!(benches);
