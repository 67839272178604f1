//! Each kernel of the pipeline against the CPU reference, on random valid
//! particle sets (a fresh seed each run, printed on failure), on PoCL.

use ocl::prm::Float4;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::reference::{self, Particles};
use super::{BoundarySet, Model, Pipeline, Placement, StepRecord, Tuning};
use crate::scene::*;

pub(crate) use crate::test_device::opencl;

fn tuning() -> Tuning {
    Tuning::for_device(opencl().device())
}

fn seeded() -> (StdRng, u64) {
    let seed = rand::rng().random();
    (StdRng::seed_from_u64(seed), seed)
}

/// A box 1 x 0.6 x 0.5 m with one periodic axis, and a model of each kind.
fn scene(kernel: KernelChoice, eos: EquationOfState, viscosity: Viscosity, periodic: Periodic) -> Scene {
    Scene {
        name: "random".into(),
        description: String::new(),
        warning: None,
        dimensions: 3,
        domain: Aabb { min: [0.0, 0.0, 0.0], max: [1.0, 0.6, 0.5] },
        periodic,
        spacing: 0.03,
        fluid: vec![FluidBlock { min: [0.0; 3], max: [0.3, 0.3, 0.3], velocity: InitialVelocity::Rest }],
        obstacles: vec![],
        tank_motion: None,
        damping: vec![],
        physics: Physics {
            gravity: [0.0, -9.81, 0.0],
            rest_density: 1000.0,
            smoothing_length: SmoothingLength::Metres(if kernel == KernelChoice::Mueller { 0.1 } else { 0.05 }),
            kernel,
            density: DensityMethod::Summation,
            pressure: PressureSolver::EquationOfState,
            equation_of_state: Some(eos),
            viscosity,
            walls: Walls::Reflect { restitution: 0.4 },
            time_step: TimeStep::Fixed(1e-3),
            neighbour_search: NeighbourSearch::OctantMap,
            cell_order: CellOrder::Index,
            cell_width: CellWidth::SupportRadius,
            interaction: Interaction::Separate,
            neighbours_to_find: Some(512),
            max_compression: 1.0,
            shifting: Shifting::None,
        },
        probes: Probes::default(),
    }
}

/// `scene` in two dimensions, with room for 1024 neighbours: the random
/// set's cluster holds more than 512 in 2D with Mueller's long support and
/// with Morris's models.
fn planar(mut scene: Scene) -> Scene {
    scene.dimensions = 2;
    scene.physics.neighbours_to_find = Some(1024);
    scene
}

/// The searches every kernel is tested over: the thesis's octant map, and
/// the cell list with either cell order and either cell width.
const SEARCHES: [(NeighbourSearch, CellOrder, CellWidth); 5] = [
    (NeighbourSearch::OctantMap, CellOrder::Index, CellWidth::SupportRadius),
    (NeighbourSearch::CellList, CellOrder::Index, CellWidth::SupportRadius),
    (NeighbourSearch::CellList, CellOrder::Morton, CellWidth::SupportRadius),
    (NeighbourSearch::CellList, CellOrder::Index, CellWidth::HalfSupportRadius),
    (NeighbourSearch::CellList, CellOrder::Morton, CellWidth::HalfSupportRadius),
];

/// `scene` with a search (the cell list stores no lists, so it has no cap).
fn with_search(mut scene: Scene, (search, order, width): (NeighbourSearch, CellOrder, CellWidth)) -> Scene {
    if search == NeighbourSearch::CellList {
        scene.physics.neighbours_to_find = None;
    }
    scene.physics.neighbour_search = search;
    scene.physics.cell_order = order;
    scene.physics.cell_width = width;
    scene
}

/// Every model with every search, labelled.
fn models_and_searches() -> Vec<(Scene, String)> {
    models()
        .into_iter()
        .flat_map(|scene| {
            SEARCHES.into_iter().map(move |search| {
                let scene = with_search(scene.clone(), search);
                let label = format!(
                    "{}D {:?} {:?} {:?} {:?} {:?}, {:?} {:?} {:?}",
                    scene.dimensions,
                    scene.physics.walls,
                    scene.physics.kernel,
                    scene.physics.density,
                    scene.physics.interaction,
                    scene.periodic,
                    search.0,
                    search.1,
                    search.2
                );
                (scene, label)
            })
        })
        .collect()
}

/// `scene` with the density rate and the forces in one pass.
fn fused(mut scene: Scene) -> Scene {
    scene.physics.interaction = Interaction::Fused;
    scene
}

/// `scene` with no-slip boundary-particle walls.
fn no_slip(mut scene: Scene) -> Scene {
    scene.physics.walls = Walls::BoundaryParticles { layers: 2, slip: Slip::NoSlip };
    scene
}

fn models() -> Vec<Scene> {
    let tait =
        EquationOfState::Tait { speed_of_sound: 30.0, gamma: 7.0, clamp_negative: false, background_pressure: 0.0 };
    // the clamp also cuts the mirrored wall pressure (forces.cl)
    let clamped =
        EquationOfState::Tait { speed_of_sound: 30.0, gamma: 7.0, clamp_negative: true, background_pressure: 0.0 };
    let continuity = Scene {
        physics: Physics {
            density: DensityMethod::Continuity { diffusion: 0.1 },
            ..scene(KernelChoice::Wendland, clamped, Viscosity::Artificial { alpha: 0.05 }, Periodic::default()).physics
        },
        ..scene(KernelChoice::Wendland, tait, Viscosity::None, Periodic { x: false, y: true, z: false })
    };
    vec![
        scene(
            KernelChoice::Mueller,
            EquationOfState::Linear { stiffness: 3.0 },
            Viscosity::Laplacian { dynamic_viscosity: 0.5 },
            Periodic { x: true, y: false, z: false },
        ),
        scene(
            KernelChoice::Wendland,
            tait,
            Viscosity::Artificial { alpha: 0.1 },
            Periodic { x: false, y: false, z: true },
        ),
        scene(KernelChoice::CubicSpline, tait, Viscosity::None, Periodic::default()),
        continuity.clone(),
        // two-dimensional: quadrant search, 2D normalisations
        planar(scene(
            KernelChoice::Mueller,
            EquationOfState::Linear { stiffness: 3.0 },
            Viscosity::Laplacian { dynamic_viscosity: 0.5 },
            Periodic { x: true, y: false, z: false },
        )),
        Scene {
            dimensions: 2,
            ..scene(KernelChoice::CubicSpline, tait, Viscosity::Artificial { alpha: 0.1 }, Periodic::default())
        },
        // Mueller's half-sum pressure term with continuity (and its mirrored wall term)
        planar(Scene {
            physics: Physics {
                density: DensityMethod::Continuity { diffusion: 0.1 },
                ..scene(
                    KernelChoice::Mueller,
                    EquationOfState::Linear { stiffness: 3.0 },
                    Viscosity::Laplacian { dynamic_viscosity: 0.5 },
                    Periodic::default(),
                )
                .physics
            },
            ..scene(KernelChoice::Mueller, tait, Viscosity::None, Periodic::default())
        }),
        // Morris viscosity with a kernel of support 2h, in 3D and in 2D; the
        // soft linear equation of state keeps the viscous part a large share
        // of the acceleration the test compares
        scene(
            KernelChoice::CubicSpline,
            EquationOfState::Linear { stiffness: 3.0 },
            Viscosity::Morris { dynamic_viscosity: 5.0 },
            Periodic { x: false, y: false, z: true },
        ),
        planar(scene(
            KernelChoice::Wendland,
            EquationOfState::Linear { stiffness: 3.0 },
            Viscosity::Morris { dynamic_viscosity: 5.0 },
            Periodic { x: true, y: true, z: false },
        )),
        // no-slip walls: Morris's wall term with the physical viscosity, in 3D and 2D (fused)
        no_slip(scene(
            KernelChoice::Wendland,
            EquationOfState::Linear { stiffness: 3.0 },
            Viscosity::Morris { dynamic_viscosity: 5.0 },
            Periodic::default(),
        )),
        fused(no_slip(planar(Scene {
            physics: Physics {
                density: DensityMethod::Continuity { diffusion: 0.1 },
                ..scene(
                    KernelChoice::CubicSpline,
                    tait,
                    Viscosity::Morris { dynamic_viscosity: 5.0 },
                    Periodic::default(),
                )
                .physics
            },
            ..scene(KernelChoice::CubicSpline, tait, Viscosity::None, Periodic::default())
        }))),
        // the continuity model (index 3) with the density rate and forces in one pass, in 3D and 2D
        fused(continuity.clone()),
        fused(planar(continuity)),
    ]
}

/// Random particles: most uniform in the box, a dense cluster in one cell,
/// a slab hugging the periodic or wall faces, and some boundary particles.
fn random_particles(rng: &mut StdRng, scene: &Scene, model: &Model, n: usize) -> Particles {
    let d = &scene.domain;
    let mut p = Particles::default();
    let size = d.size();
    let cell = model.grid.cell_size;
    for i in 0..n {
        let mut x = [0.0; 3];
        for a in 0..3 {
            let u: f64 = rng.random();
            x[a] = match i % 5 {
                // a cluster inside one cell
                0 => d.min[a] + cell[a] * (0.2 + 0.6 * u),
                // close to the low or high face
                1 => {
                    if rng.random_bool(0.5) {
                        d.min[a] + 0.02 * u * size[a]
                    } else {
                        d.max[a] - 0.02 * u * size[a]
                    }
                }
                _ => d.min[a] + u * size[a] * 0.999,
            };
        }
        let planar = scene.dimensions == 2;
        if planar {
            x[2] = 0.0;
        }
        p.position.push(x);
        let vz = if planar { 0.0 } else { rng.random_range(-1.0..1.0) };
        p.velocity.push([rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), vz]);
        let boundary = i % 11 == 3;
        p.boundary.push(boundary);
        p.mass.push(if boundary { model.particle_mass * rng.random_range(0.5..1.5) } else { model.particle_mass });
        p.wall.push(if boundary { random_wall_site(rng, planar, scene.spacing) } else { [0.0; 4] });
        p.density.push(model.rest_density * rng.random_range(0.98..1.03));
    }
    // leave the upper part of the box empty so the grid has runs of empty cells
    for x in &mut p.position {
        x[1] = d.min[1] + (x[1] - d.min[1]) * 0.6;
        // and no coordinate within 1e-5 of a cell face, where the device's f32
        // cell and the reference's f64 cell may differ (a tie, not an error)
        // (moved further from the face on the side it is on)
        for a in 0..scene.dimensions as usize {
            let f = (x[a] - model.grid.min[a]) / cell[a];
            if (f - f.round()).abs() < 1e-5 {
                x[a] += if f < f.round() { -2e-5 } else { 2e-5 } * cell[a];
            }
        }
    }
    p
}

/// A random unit normal (in the plane, in 2D) and a depth of up to 3 spacings.
fn random_wall_site(rng: &mut StdRng, planar: bool, dp: f64) -> [f64; 4] {
    loop {
        let n: [f64; 3] = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            if planar { 0.0 } else { rng.random_range(-1.0..1.0) },
        ];
        let length = reference::length(n);
        if (0.2..=1.0).contains(&length) {
            return [n[0] / length, n[1] / length, n[2] / length, rng.random_range(0.0..3.0) * dp];
        }
    }
}

/// A pipeline holding `p`: its fluid particles as the fluid state (particle
/// id k for the k-th fluid particle of `p`), its boundary particles as the
/// boundary set.
struct Placed {
    pipeline: Pipeline,
    /// The index in `p` of each fluid particle id, and of each boundary particle given.
    fluid: Vec<usize>,
    boundary: Vec<usize>,
}

fn f4(v: [f64; 3], w: f64) -> Float4 {
    Float4::new(v[0] as f32, v[1] as f32, v[2] as f32, w as f32)
}

fn place(model: &Model, p: &Particles, obstacles: &[Float4], tuning: Tuning) -> Placed {
    place_in(model, p, obstacles, tuning, 0)
}

/// As [`place`], in buffers that hold `spare` more fluid particles than `p` has.
fn place_in(model: &Model, p: &Particles, obstacles: &[Float4], tuning: Tuning, spare: usize) -> Placed {
    let n = p.position.len();
    let fluid: Vec<usize> = (0..n).filter(|&i| !p.boundary[i]).collect();
    let boundary: Vec<usize> = (0..n).filter(|&i| p.boundary[i]).collect();
    let position: Vec<Float4> = boundary.iter().map(|&i| f4(p.position[i], p.mass[i])).collect();
    let site = |i: usize| f4([p.wall[i][0], p.wall[i][1], p.wall[i][2]], p.wall[i][3]);
    let wall: Vec<Float4> = boundary.iter().map(|&i| site(i)).collect();
    let boundary_set = BoundarySet { position: &position, wall: &wall, obstacles, ..BoundarySet::default() };
    let mut pipeline = Pipeline::new(opencl(), model, fluid.len() + spare, boundary_set, tuning).unwrap();
    pipeline.set_particle_count(fluid.len()).unwrap();
    let mut placed = Placed { pipeline, fluid, boundary };
    placed.upload(p);
    placed
}

impl Placed {
    /// Writes the fluid state of `p` (the boundary set stays as placed).
    fn upload(&mut self, p: &Particles) {
        let position: Vec<Float4> = self.fluid.iter().map(|&i| f4(p.position[i], p.mass[i])).collect();
        let velocity: Vec<Float4> = self.fluid.iter().map(|&i| f4(p.velocity[i], 0.0)).collect();
        let ids: Vec<u32> = (0..self.fluid.len() as u32).collect();
        let density: Vec<f32> = self.fluid.iter().map(|&i| p.density[i] as f32).collect();
        self.pipeline.upload(&position, &velocity, &ids, &density).unwrap();
    }

    /// The index in `p` of each particle in the device's order: the fluid
    /// (sorted order), then the boundary set (its stored order).
    fn device_order(&self) -> Vec<usize> {
        let ids = self.pipeline.read(|b| &b.state.particle_id).unwrap();
        let fluid = ids.iter().take(self.fluid.len()).map(|&id| self.fluid[id as usize]);
        let boundary = self.pipeline.boundary_order().iter().map(|&b| self.boundary[b as usize]);
        fluid.chain(boundary).collect()
    }

    /// The reference particles in the device's order (f32-rounded, as
    /// uploaded), the boundary particles with the weights the device gave
    /// them (Akinci's with summation density, checked on their own below).
    fn sorted_reference(&self, p: &Particles) -> Particles {
        let mut sorted = reorder(&rounded(p), &self.device_order());
        let weights = self.pipeline.read(|b| &b.boundary_position).unwrap();
        for (b, w) in weights.iter().take(self.boundary.len()).enumerate() {
            sorted.mass[self.fluid.len() + b] = super::mass_of((*w).into()) as f64;
            // the walls placed here stand still
            sorted.velocity[self.fluid.len() + b] = [0.0; 3];
        }
        sorted
    }

    fn fluid_count(&self) -> usize {
        self.fluid.len()
    }
}

/// `p` rounded to f32, as the device holds it.
fn rounded(p: &Particles) -> Particles {
    let r = |v: &[f64; 3]| v.map(|x| x as f32 as f64);
    Particles {
        position: p.position.iter().map(r).collect(),
        velocity: p.velocity.iter().map(r).collect(),
        mass: p.mass.iter().map(|&w| w as f32 as f64).collect(),
        boundary: p.boundary.clone(),
        wall: p.wall.iter().map(|w| w.map(|x| x as f32 as f64)).collect(),
        density: p.density.iter().map(|&d| d as f32 as f64).collect(),
    }
}

/// A record with a time step `dt`, running and with no target (tests drive
/// integrate and the density update with it).
fn record_with_dt(dt: f64) -> StepRecord {
    StepRecord { next_dt: dt as f32, ..StepRecord::start() }
}

#[test]
fn voxel_neighbours_match_the_reference() {
    for scene in models() {
        for order in [CellOrder::Index, CellOrder::Morton] {
            let scene = with_search(scene.clone(), (NeighbourSearch::OctantMap, order, CellWidth::SupportRadius));
            let model = Model::new(&scene);
            let pipeline = Pipeline::new(opencl(), &model, 10, BoundarySet::default(), tuning()).unwrap();
            let device = pipeline.read(|b| &b.voxel_neighbours).unwrap();
            let expected = reference::voxel_neighbours(&model.grid);
            assert_eq!(device, expected, "{:?} {order:?} grid {:?}", scene.periodic, model.grid);
        }
    }
}

#[test]
fn grid_sort_cell_tables_and_neighbour_map_match_the_reference() {
    let (mut rng, seed) = seeded();
    // the two neighbour-map layouts take turns
    for (index, (scene, label)) in models_and_searches().into_iter().enumerate() {
        let tuning = Tuning { interleaved_neighbours: index % 2 == 1, ..tuning() };
        let model = Model::new(&scene);
        let p = random_particles(&mut rng, &scene, &model, 1500);
        let mut placed = place(&model, &p, &[], tuning);
        placed.pipeline.find_neighbours(false).unwrap();
        let label = format!("seed {seed}, {label}");
        let order = placed.device_order();
        let rounded = rounded(&p);
        let keys = reference::hash(&model.grid, &rounded.position);
        // the fluid in the stable sort by key of their ids, the boundary set likewise
        let nf = placed.fluid_count();
        for (set, range) in [("fluid", 0..nf), ("boundary", nf..order.len())] {
            let members: Vec<usize> = if set == "fluid" { placed.fluid.clone() } else { placed.boundary.clone() };
            let member_keys: Vec<u32> = members.iter().map(|&i| keys[i]).collect();
            let expected: Vec<usize> =
                reference::sort_by_cell(&member_keys).iter().map(|&k| members[k as usize]).collect();
            assert_eq!(order[range.clone()], expected[..], "{label}: the {set} set is not in the stable sort by key");
            let sorted_keys: Vec<u32> = expected.iter().map(|&i| keys[i]).collect();
            let table = if set == "fluid" {
                placed.pipeline.read(|b| &b.cell_start).unwrap()
            } else {
                placed.pipeline.read(|b| &b.boundary_cell_start).unwrap()
            };
            assert_eq!(table, reference::cell_start(model.grid.key_count(), &sorted_keys), "{label}: {set} cell table");
        }
        assert_eq!(
            placed.pipeline.read(|b| &b.particle_cell).unwrap()[..nf],
            order[..nf].iter().map(|&i| keys[i]).collect::<Vec<_>>()[..],
            "{label}"
        );
        if scene.physics.neighbour_search == NeighbourSearch::CellList {
            continue;
        }
        let overflow = placed.pipeline.overflow().unwrap();
        assert_eq!(overflow, 0, "{label}: the test's neighbour cap is too small");
        let sorted = placed.sorted_reference(&p);
        let expected = reference::neighbours(&model.grid, &sorted.position, model.kernel.support_radius);
        let lists = placed.pipeline.neighbour_lists().unwrap();
        let radius = model.kernel.support_radius;
        for i in 0..nf {
            let mut found: Vec<usize> = lists[i].iter().map(|&j| j as usize).collect();
            found.sort();
            // pairs within 1e-5 R of the support radius may fall either way in f32
            let borderline = |j: &usize| {
                let d = model.grid.displacement(sorted.position[i], sorted.position[*j]);
                ((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - radius).abs() < 1e-5 * radius
            };
            let want: Vec<usize> = expected[i].iter().copied().filter(|j| !borderline(j)).collect();
            let got: Vec<usize> = found.into_iter().filter(|j| !borderline(j)).collect();
            assert_eq!(got, want, "{label}: neighbours of sorted particle {i}");
        }
    }
}

#[test]
fn neighbour_cap_overflow_is_counted() {
    let (mut rng, seed) = seeded();
    let mut scene = models().remove(1);
    scene.physics.neighbours_to_find = Some(8);
    let model = Model::new(&scene);
    let p = random_particles(&mut rng, &scene, &model, 800);
    let mut placed = place(&model, &p, &[], tuning());
    placed.pipeline.find_neighbours(false).unwrap();
    let sorted = placed.sorted_reference(&p);
    let expected = reference::neighbours(&model.grid, &sorted.position, model.kernel.support_radius);
    let over = expected.iter().zip(&sorted.boundary).filter(|(e, b)| !**b && e.len() > 8).count() as i64;
    let counted = placed.pipeline.overflow().unwrap() as i64;
    assert!((counted - over).abs() <= 2, "seed {seed}: overflow {counted}, reference {over}");
    let counts = placed.pipeline.read(|b| &b.neighbour_count).unwrap();
    assert!(counts.iter().all(|c| c[0] <= c[1] && c[1] <= 8), "seed {seed}");
}

/// Relative error of each vector against the reference, scaled by the RMS
/// of the reference so near-zero entries are judged against the field's size.
fn worst_error(got: &[[f64; 3]], want: &[[f64; 3]]) -> f64 {
    let rms = (want.iter().map(|v| v.iter().map(|x| x * x).sum::<f64>()).sum::<f64>() / want.len() as f64).sqrt();
    got.iter()
        .zip(want)
        .map(|(g, w)| ((0..3).map(|a| (g[a] - w[a]).powi(2)).sum::<f64>()).sqrt() / (rms + 1e-12))
        .fold(0.0, f64::max)
}

/// A jittered lattice of 10 x 8 (x 8) points, its bottom row boundary
/// particles (realistic neighbour counts and densities), random velocities.
fn jittered_lattice(rng: &mut StdRng, scene: &Scene, model: &Model) -> Particles {
    let mut p = Particles::default();
    let dp = scene.spacing;
    for z in 0..(if scene.dimensions == 2 { 1 } else { 8 }) {
        for y in 0..8 {
            for x in 0..10 {
                let mut jitter = || rng.random_range(-0.2..0.2) * dp;
                let pos =
                    [0.1 + x as f64 * dp + jitter(), 0.02 + y as f64 * dp + jitter(), 0.01 + z as f64 * dp + jitter()];
                let mut pos = pos.map(|c| c.max(0.0));
                let mut vel = [0.0; 3].map(|_| rng.random_range(-0.5..0.5));
                if scene.dimensions == 2 {
                    pos[2] = 0.0;
                    vel[2] = 0.0;
                }
                p.position.push(pos);
                p.velocity.push(vel);
                let boundary = y == 0;
                p.boundary.push(boundary);
                p.mass.push(if boundary { 0.8 * model.particle_mass } else { model.particle_mass });
                // a floor: the normal up, the depth below a surface half a spacing above the row
                p.wall.push(if boundary { [0.0, 1.0, 0.0, 0.02 + 0.5 * dp - pos[1]] } else { [0.0; 4] });
                p.density.push(model.rest_density * rng.random_range(0.98..1.03));
            }
        }
    }
    p
}

fn read_vectors(pipeline: &Pipeline, pick: impl Fn(&super::Buffers) -> &ocl::Buffer<Float4>) -> Vec<[f64; 3]> {
    pipeline.read(pick).unwrap().iter().map(|a| [a[0] as f64, a[1] as f64, a[2] as f64]).collect()
}

#[test]
fn density_pressure_acceleration_and_integration_match_the_reference() {
    let (mut rng, seed) = seeded();
    // the two neighbour-map layouts take turns
    for (index, (scene, label)) in models_and_searches().into_iter().enumerate() {
        let tuning = Tuning { interleaved_neighbours: index % 2 == 1, ..tuning() };
        let model = Model::new(&scene);
        let p = jittered_lattice(&mut rng, &scene, &model);
        let mut placed = place(&model, &p, &[], tuning);
        let nf = placed.fluid_count();
        placed.pipeline.find_neighbours(false).unwrap();
        placed.pipeline.compute_forces(false).unwrap();
        let sorted = placed.sorted_reference(&p);
        let neighbours = reference::neighbours(&model.grid, &sorted.position, model.kernel.support_radius);
        // nothing integrated since the upload: the carried density stays
        let (density, pressure) = reference::density_pressure(&model, &sorted, &neighbours, 0.0);
        let label = format!("seed {seed}, {label}");
        check_density_pressure(&placed.pipeline, &model, &density[..nf], &pressure[..nf], &vec![0.0; nf], &label);
        let want = reference::acceleration(&model, &sorted, &neighbours, &density, &pressure);
        let got = read_vectors(&placed.pipeline, |b| b.acceleration());
        let err = worst_error(&got[..nf], &want[..nf]);
        // pressure differences of nearly equal f32 pressures: 1e-3 of the RMS
        assert!(err < 1e-3, "{label}: acceleration error {err}");
        let want_rate = reference::density_rate(&model, &sorted, &neighbours);
        if let DensityMethod::Continuity { .. } = model.density {
            check_density_rate(&advanced_rate(&mut placed.pipeline, &sorted, nf), &want_rate[..nf], &label);
            placed.upload(&p);
            placed.pipeline.find_neighbours(false).unwrap();
            placed.pipeline.compute_forces(false).unwrap();
        }
        // the fused pass keeps the rate for the next step's prediction
        let kept_rate: Vec<f64> =
            placed.pipeline.read(|b| &b.density_rate).unwrap().iter().map(|&r| r as f64).collect();
        if model.fused() {
            check_density_rate(&kept_rate[..nf], &want_rate[..nf], &format!("{label}, kept"));
        }

        let dt = 2e-3;
        placed.pipeline.write_record(&record_with_dt(dt)).unwrap();
        placed.pipeline.integrate().unwrap();
        let state = placed.pipeline.read_state().unwrap();
        let mut moved = sorted.clone();
        reference::integrate(&model, &mut moved, &got, dt, &[]);
        for i in 0..nf {
            for a in 0..3 {
                let x = state.position[i][a] as f64;
                assert!((x - moved.position[i][a]).abs() < 1e-5, "{label}: position {i} axis {a}");
                let v = state.velocity[i][a] as f64;
                assert!((v - moved.velocity[i][a]).abs() < 1e-4, "{label}: velocity {i} axis {a}");
            }
        }

        // the next force computation advances the carried density over dt by
        // its rate at the new positions and velocities
        let mut before = device_particles(&state);
        before.density = placed.pipeline.read(|b| &b.state.density).unwrap().iter().map(|&d| d as f64).collect();
        placed.pipeline.find_neighbours(true).unwrap();
        placed.pipeline.compute_forces(true).unwrap();
        let order = placed.pipeline.read(|b| &b.state.particle_id).unwrap();
        let slot: std::collections::HashMap<u32, usize> =
            state.particle_id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
        let fluid_now: Vec<usize> = order.iter().map(|id| slot[id]).collect();
        let mut next = reorder(&before, &fluid_now);
        let walls = sorted.position.len() - nf;
        append(&mut next, &reorder(&sorted, &(nf..nf + walls).collect::<Vec<_>>()));
        let neighbours = reference::neighbours(&model.grid, &next.position, model.kernel.support_radius);
        let (density, pressure) = reference::density_pressure(&model, &next, &neighbours, dt);
        // the rate's f32 error (1e-3 of it, as above) carried over dt
        let slack: Vec<f64> =
            reference::density_rate(&model, &next, &neighbours).iter().map(|r| 1e-3 * (r * dt).abs()).collect();
        let next_label = format!("{label}, next step");
        check_density_pressure(&placed.pipeline, &model, &density[..nf], &pressure[..nf], &slack[..nf], &next_label);
        if model.fused() {
            // the forces took the pressure of the carried density extrapolated
            // by the kept rate over dt, in the new order
            let predicted: Vec<f64> = (0..next.position.len())
                .map(|k| if k < nf { model.pressure(next.density[k] + dt * kept_rate[fluid_now[k]]) } else { 0.0 })
                .collect();
            let got = placed.pipeline.read(|b| &b.predicted_pressure).unwrap();
            let scale = model.pressure(model.rest_density * 1.01).abs().max(1.0);
            for k in 0..nf {
                let carried = (model.pressure(next.density[k] * (1.0 + 1e-5)) - model.pressure(next.density[k])).abs();
                let tolerance = 1e-3 * scale
                    + 2.0 * carried
                    + (model.pressure(next.density[k] + slack[k]) - model.pressure(next.density[k])).abs();
                assert!(
                    (got[k] as f64 - predicted[k]).abs() <= tolerance,
                    "{next_label}: predicted pressure {k}: {} vs {}",
                    got[k],
                    predicted[k]
                );
            }
            let want = reference::acceleration(&model, &next, &neighbours, &next.density, &predicted);
            let got = read_vectors(&placed.pipeline, |b| b.acceleration());
            let err = worst_error(&got[..nf], &want[..nf]);
            assert!(err < 1e-3, "{next_label}: fused acceleration error {err}");
        }
    }
}

/// The device's fluid densities and pressures against the reference's, each
/// density within `slack` (kg/m^3) more than f32 summation allows.
fn check_density_pressure(
    pipeline: &Pipeline,
    model: &Model,
    density: &[f64],
    pressure: &[f64],
    slack: &[f64],
    label: &str,
) {
    let got_density = pipeline.read(|b| &b.state.density).unwrap();
    let got_pressure = pipeline.read(|b| &b.pressure).unwrap();
    for i in 0..density.len() {
        // f32 sums of ~100 terms: 1e-5 relative on density
        let tolerance = 1e-5 * density[i] + slack[i];
        assert!(
            (got_density[i] as f64 - density[i]).abs() <= tolerance,
            "{label}: density {i}: {} vs {}",
            got_density[i],
            density[i]
        );
        // pressure amplifies density's rounding by up to gamma rho0/(rho - rho0)
        // (the equation of state's slope at this density, for dense pairs)
        let scale = model.pressure(model.rest_density * 1.01).abs().max(1.0);
        let carried = (model.pressure(density[i] + tolerance) - model.pressure(density[i])).abs();
        assert!(
            (got_pressure[i] as f64 - pressure[i]).abs() <= 1e-3 * scale + 2.0 * carried,
            "{label}: pressure {i}: {} vs {} at density {}",
            got_pressure[i],
            pressure[i],
            density[i]
        );
    }
}

/// The continuity density rate the device finds for the state placed: the
/// density a step of 1 ms advances to, less the carried one (`sorted`'s),
/// over the step (short enough to keep clear of the density's floor).
fn advanced_rate(pipeline: &mut Pipeline, sorted: &Particles, fluid: usize) -> Vec<f64> {
    const DT: f64 = 1e-3;
    pipeline.write_record(&record_with_dt(DT)).unwrap();
    pipeline.compute_forces(true).unwrap();
    let advanced = pipeline.read(|b| &b.state.density).unwrap();
    (0..fluid).map(|i| (advanced[i] as f64 - sorted.density[i] as f32 as f64) / (DT as f32 as f64)).collect()
}

/// Continuity density rates against the reference's.
fn check_density_rate(got: &[f64], want: &[f64], label: &str) {
    let rms = (want.iter().map(|r| r * r).sum::<f64>() / want.len() as f64).sqrt();
    for i in 0..want.len() {
        // f32 sums of ~70 terms of both signs: 1e-3 of the RMS rate
        assert!((got[i] - want[i]).abs() < 1e-3 * rms, "{label}: density rate {i}: {} vs {}", got[i], want[i]);
    }
}

/// The device's fluid state as reference particles (exact f32 values, sorted order).
fn device_particles(state: &super::DeviceParticles) -> Particles {
    let xyz = |v: &[f32; 4]| [v[0] as f64, v[1] as f64, v[2] as f64];
    Particles {
        position: state.position.iter().map(xyz).collect(),
        velocity: state.velocity.iter().map(xyz).collect(),
        mass: state.position.iter().map(|&p| super::mass_of(p) as f64).collect(),
        boundary: vec![false; state.position.len()],
        wall: vec![[0.0; 4]; state.position.len()],
        density: vec![],
    }
}

/// `p` taken in the order `indices`.
fn reorder(p: &Particles, indices: &[usize]) -> Particles {
    let density = |k: usize| p.density.get(k).copied().unwrap_or(0.0);
    Particles {
        position: indices.iter().map(|&k| p.position[k]).collect(),
        velocity: indices.iter().map(|&k| p.velocity[k]).collect(),
        mass: indices.iter().map(|&k| p.mass[k]).collect(),
        boundary: indices.iter().map(|&k| p.boundary[k]).collect(),
        wall: indices.iter().map(|&k| p.wall[k]).collect(),
        density: indices.iter().map(|&k| density(k)).collect(),
    }
}

/// Appends the particles of `more` to `p`.
fn append(p: &mut Particles, more: &Particles) {
    p.position.extend_from_slice(&more.position);
    p.velocity.extend_from_slice(&more.velocity);
    p.mass.extend_from_slice(&more.mass);
    p.boundary.extend_from_slice(&more.boundary);
    p.wall.extend_from_slice(&more.wall);
    p.density.extend_from_slice(&more.density);
}

/// A jittered lattice filling a periodic box of `cells` spacings a side
/// (fluid only, random velocities), with lattice points on the box's faces
/// so that some particles sit just inside either side of each face.
fn periodic_jittered_lattice(rng: &mut StdRng, scene: &Scene, model: &Model, cells: usize) -> Particles {
    let dp = scene.spacing;
    let mut p = Particles::default();
    let planar = scene.dimensions == 2;
    for z in 0..(if planar { 1 } else { cells }) {
        for y in 0..cells {
            for x in 0..cells {
                let mut place = |i: usize, a: usize| {
                    let size = scene.domain.size()[a];
                    (i as f64 * dp + rng.random_range(-0.2..0.2) * dp).rem_euclid(size)
                };
                let pos = [place(x, 0), place(y, 1), if planar { 0.0 } else { place(z, 2) }];
                p.position.push(pos);
                let mut speed = || rng.random_range(-0.5..0.5);
                p.velocity.push([speed(), speed(), if planar { 0.0 } else { speed() }]);
                p.boundary.push(false);
                p.wall.push([0.0; 4]);
                p.mass.push(model.particle_mass);
                p.density.push(model.rest_density);
            }
        }
    }
    p
}

#[test]
fn the_carried_density_stops_at_what_summation_gives_a_lone_particle() {
    let (mut rng, seed) = seeded();
    let continuity = |scene: &Scene| matches!(scene.physics.density, DensityMethod::Continuity { .. });
    let (mut floored, mut fluid) = (0, 0);
    for (scene, label) in models_and_searches().into_iter().filter(|(scene, _)| continuity(scene)) {
        let model = Model::new(&scene);
        let mut p = jittered_lattice(&mut rng, &scene, &model);
        // a third of the fluid drained close to the floor m W(0), as splash
        // particles leaving an impact are
        let floor = model.particle_mass * model.kernel.w(0.0);
        for (rho, &boundary) in p.density.iter_mut().zip(&p.boundary) {
            if !boundary && rng.random_bool(1.0 / 3.0) {
                *rho = floor * rng.random_range(1.0..1.2);
            }
        }
        let mut placed = place(&model, &p, &[], tuning());
        let nf = placed.fluid_count();
        placed.pipeline.find_neighbours(false).unwrap();
        let sorted = placed.sorted_reference(&p);
        let neighbours = reference::neighbours(&model.grid, &sorted.position, model.kernel.support_radius);
        // a step long enough for a good part of them to reach it
        let dt = 0.05;
        placed.pipeline.write_record(&record_with_dt(dt)).unwrap();
        placed.pipeline.compute_forces(true).unwrap();
        let (density, pressure) = reference::density_pressure(&model, &sorted, &neighbours, dt);
        let rate = reference::density_rate(&model, &sorted, &neighbours);
        let slack: Vec<f64> = rate.iter().map(|r| 1e-3 * (r * dt).abs()).collect();
        let label = format!("seed {seed}, {label}");
        check_density_pressure(&placed.pipeline, &model, &density[..nf], &pressure[..nf], &slack[..nf], &label);
        floored += (0..nf).filter(|&i| sorted.density[i] + dt * rate[i] < floor).count();
        fluid += nf;
        // (the particles' masses are f32-rounded)
        assert!(density[..nf].iter().all(|&rho| rho >= floor * (1.0 - 1e-6)), "{label}");
    }
    assert!(floored > fluid / 20, "only {floored} of {fluid} particles reach the floor: a test of nothing");
}

#[test]
fn particle_shifting_matches_the_reference_and_wraps_across_periodic_faces() {
    let (mut rng, seed) = seeded();
    let tait =
        EquationOfState::Tait { speed_of_sound: 10.0, gamma: 7.0, clamp_negative: false, background_pressure: 0.0 };
    for (index, (dimensions, search)) in [2, 3].into_iter().flat_map(|d| SEARCHES.map(|s| (d, s))).enumerate() {
        let tuning = Tuning { interleaved_neighbours: index % 2 == 1, ..tuning() };
        // in 3D 2.33 support radii a side: 2 cells of the support radius and 4
        // of half of it, fewer than a particle's span of 3 (5) cells
        let cells = if dimensions == 2 { 20 } else { 7 };
        let mut scene = scene(KernelChoice::Wendland, tait, Viscosity::None, Periodic { x: true, y: true, z: true });
        scene.dimensions = dimensions;
        scene.periodic.z = dimensions == 3;
        scene.spacing = 0.03;
        scene.domain = Aabb { min: [0.0; 3], max: [cells as f64 * scene.spacing; 3] };
        scene.fluid = vec![FluidBlock { min: [0.0; 3], max: scene.domain.max, velocity: InitialVelocity::Rest }];
        scene.physics.smoothing_length = SmoothingLength::Spacings(1.5);
        scene.physics.shifting = Shifting::Fickian { coefficient: 16.0 };
        let scene = with_search(scene, search);
        scene.validate().unwrap();
        let model = Model::new(&scene);
        let p = periodic_jittered_lattice(&mut rng, &scene, &model, cells);
        let n = p.position.len();
        let mut placed = place(&model, &p, &[], tuning);
        placed.pipeline.find_neighbours(false).unwrap();
        placed.pipeline.compute_forces(false).unwrap();
        let sorted = placed.sorted_reference(&p);
        let neighbours = reference::neighbours(&model.grid, &sorted.position, model.kernel.support_radius);
        let (density, _) = reference::density_pressure(&model, &sorted, &neighbours, 0.0);
        let want = reference::concentration_gradient(&model, &sorted, &neighbours, &density);
        let got = read_vectors(&placed.pipeline, |b| &b.shift);
        let label = format!("seed {seed}, {dimensions}D, {search:?}");
        // f32 sums of ~30 (2D) to ~110 (3D) terms that nearly cancel: 1e-3 of the RMS
        let err = worst_error(&got, &want);
        assert!(err < 1e-3, "{label}: concentration gradient error {err}");

        // a shift of up to 0.3 spacings, so particles on the faces cross them:
        // D = A h |v|max dt, with |v|max and dt in the record
        let largest = got.iter().map(|g| (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt()).fold(0.0, f64::max);
        let coefficient = 0.3 * scene.spacing / largest;
        let dt = 1e-3;
        let max_speed = coefficient / (16.0 * model.kernel.smoothing_length * dt);
        let record = StepRecord { max_speed: max_speed as f32, ..record_with_dt(dt) };
        placed.pipeline.write_record(&record).unwrap();
        let zeros = vec![Float4::new(0.0, 0.0, 0.0, 0.0); n];
        let still = vec![Float4::new(0.0, 0.0, 0.0, 0.0); n];
        // no motion of its own: velocities and accelerations zero, so the shift alone moves them
        placed.pipeline.write_acceleration(&zeros).unwrap();
        let state = placed.pipeline.read_state().unwrap();
        let positions: Vec<Float4> = state.position.iter().map(|q| Float4::new(q[0], q[1], q[2], q[3])).collect();
        let ids = state.particle_id.clone();
        let densities = placed.pipeline.read(|b| &b.state.density).unwrap();
        placed.pipeline.upload(&positions, &still, &ids, &densities).unwrap();
        placed.pipeline.integrate().unwrap();
        let state = placed.pipeline.read_state().unwrap();
        let mut moved = sorted.clone();
        let applied = 16.0 * model.kernel.smoothing_length * (max_speed as f32 as f64) * (dt as f32 as f64);
        reference::shift(&model, &mut moved, &got, applied);
        let mut wrapped = 0;
        for i in 0..n {
            let x = state.position[i].map(|c| c as f64);
            let x = [x[0], x[1], x[2]];
            let apart = model.grid.displacement(x, moved.position[i]);
            assert!(apart.iter().all(|d| d.abs() < 1e-5), "{label}: position {i}: {x:?} vs {:?}", moved.position[i]);
            let dims = dimensions as usize;
            assert!((0..dims).all(|a| (0.0..scene.domain.max[a]).contains(&x[a])), "{label}: {i} at {x:?}");
            wrapped += (0..3).any(|a| (moved.position[i][a] - sorted.position[i][a]).abs() > 0.5 * scene.domain.max[a])
                as usize;
        }
        assert!(wrapped > 0, "{label}: no particle crossed a periodic face");
    }
}

#[test]
fn boundary_weights_match_the_reference() {
    for search in SEARCHES {
        let mut scene = with_search(models().remove(1), search);
        scene.physics.walls = Walls::BoundaryParticles { layers: 2, slip: Slip::Free };
        scene.spacing = 0.05;
        scene.physics.smoothing_length = SmoothingLength::Spacings(1.3);
        if search.0 == NeighbourSearch::OctantMap {
            scene.physics.neighbours_to_find = Some(128);
        }
        let layout = Layout::new(&scene);
        let sim = super::Simulation::new(opencl(), &scene).unwrap();
        let pipeline = sim.pipeline();
        let stored = pipeline.read(|b| &b.boundary_position).unwrap();
        let model = sim.model();
        let walls = layout.len() - layout.fluid_count;
        assert_eq!(pipeline.boundary_count(), walls);
        // the boundary particles in their stored order, as the reference sees them
        let mut p = Particles::default();
        for &b in pipeline.boundary_order() {
            let x = layout.positions[layout.fluid_count + b as usize];
            p.position.push(x.map(|c| c as f32 as f64));
            p.velocity.push([0.0; 3]);
            p.mass.push(0.0);
            p.boundary.push(true);
            p.wall.push([0.0; 4]);
        }
        let neighbours = reference::neighbours(&model.grid, &p.position, model.kernel.support_radius);
        let want = reference::boundary_weights(model, &p, &neighbours);
        for (b, w) in want.iter().enumerate() {
            let got = stored[b][3] as f64;
            assert!((got - w).abs() <= 1e-5 * w, "{search:?}: boundary weight {b}: {got} vs {w}");
        }
        // the continuity equation keeps rho0 times the lattice cell's volume
        scene.physics.density = DensityMethod::Continuity { diffusion: 0.1 };
        let sim = super::Simulation::new(opencl(), &scene).unwrap();
        let stored = sim.pipeline().read(|b| &b.boundary_position).unwrap();
        for (k, &b) in sim.pipeline().boundary_order().iter().enumerate() {
            let want = scene.physics.rest_density * layout.volumes[layout.fluid_count + b as usize];
            assert!((stored[k][3] as f64 - want).abs() <= 1e-6 * want, "{search:?}: boundary particle {b}");
        }
    }
}

#[test]
fn health_reduction_matches_the_host_maxima_counts_and_energies() {
    let (mut rng, seed) = seeded();
    let scene = models().remove(2);
    let model = Model::new(&scene);
    let n = 1000;
    let mut p = random_particles(&mut rng, &scene, &model, n);
    // two fluid particles pushed out of the domain, one through each side
    let fluid: Vec<usize> = (0..n).filter(|&i| !p.boundary[i]).collect();
    p.position[fluid[0]][0] = scene.domain.max[0] + 0.1;
    p.position[fluid[1]][1] = scene.domain.min[1] - 0.1;
    let mut placed = place(&model, &p, &[], tuning());
    placed.pipeline.find_neighbours(false).unwrap();
    placed.pipeline.compute_forces(false).unwrap();
    let health = placed.pipeline.health().unwrap();
    let velocity = placed.pipeline.read(|b| &b.state.velocity).unwrap();
    let acceleration = placed.pipeline.read(|b| b.acceleration()).unwrap();
    let density = placed.pipeline.read(|b| &b.state.density).unwrap();
    let norm = |v: &Float4| ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt();
    let nf = placed.fluid_count();
    let max = |f: &dyn Fn(usize) -> f64| (0..nf).map(f).fold(0.0, f64::max);
    let speed = max(&|i| norm(&velocity[i]));
    let accel = max(&|i| norm(&acceleration[i]));
    let compression = max(&|i| (density[i] as f64 / model.rest_density - 1.0).max(0.0));
    // f32 lengths: 1e-6 relative
    assert!((health.max_speed - speed).abs() <= 1e-6 * speed, "seed {seed}: speed {} vs {speed}", health.max_speed);
    assert!(
        (health.max_acceleration - accel).abs() <= 1e-6 * accel,
        "seed {seed}: {} vs {accel}",
        health.max_acceleration
    );
    assert!((health.max_compression - compression).abs() <= 1e-6, "seed {seed}");
    assert_eq!((health.escaped, health.non_finite), (2, 0), "seed {seed}");
    // f32 terms summed in f32, per group of 64 and then over the groups
    let sorted = placed.sorted_reference(&p);
    let (kinetic, potential) = reference::energies(&model, &sorted);
    assert!(kinetic > 0.0 && potential > 0.0, "seed {seed}");
    let close = |got: f64, want: f64| (got - want).abs() <= 1e-5 * want;
    assert!(close(health.kinetic_energy, kinetic), "seed {seed}: {} vs {kinetic}", health.kinetic_energy);
    assert!(close(health.potential_energy, potential), "seed {seed}: {} vs {potential}", health.potential_energy);

    // a NaN velocity (this model has no viscosity, so it stays in one particle)
    p.velocity[fluid[2]][0] = f64::NAN;
    placed.upload(&p);
    placed.pipeline.find_neighbours(false).unwrap();
    placed.pipeline.compute_forces(false).unwrap();
    let health = placed.pipeline.health().unwrap();
    assert_eq!(health.non_finite, 1, "seed {seed}");
    assert!(health.kinetic_energy.is_finite() && health.potential_energy.is_finite(), "seed {seed}: {health:?}");
}

#[test]
fn buffers_holding_more_particles_than_the_step_runs_over_give_the_same_step() {
    // a distributed run's rank: its own particles and ghosts, fewer than its buffers hold
    let (mut rng, seed) = seeded();
    for scene in [models().remove(0), models().pop().expect("a fused continuity model")] {
        let model = Model::new(&scene);
        let p = random_particles(&mut rng, &scene, &model, 700);
        let mut exact = place(&model, &p, &[], tuning());
        let mut roomy = place_in(&model, &p, &[], tuning(), 333);
        assert_eq!(
            (roomy.pipeline.particle_count(), roomy.pipeline.capacity()),
            (exact.fluid_count(), exact.fluid_count() + 333)
        );
        for placed in [&mut exact, &mut roomy] {
            placed.pipeline.write_record(&record_with_dt(1e-4)).unwrap();
            placed.pipeline.find_neighbours(false).unwrap();
            placed.pipeline.compute_forces(false).unwrap();
            placed.pipeline.integrate().unwrap();
            placed.pipeline.find_neighbours(true).unwrap();
            placed.pipeline.compute_forces(true).unwrap();
            placed.pipeline.finish_step(true).unwrap();
        }
        // the same kernels over the same particles in the same order: bit for bit
        let (a, b) = (exact.pipeline.carried().unwrap(), roomy.pipeline.carried().unwrap());
        let label = format!("seed {seed}: {:?}", model.density);
        assert!(a.position == b.position && a.velocity == b.velocity && a.particle_id == b.particle_id, "{label}");
        assert!(a.density == b.density && a.pressure == b.pressure && a.acceleration == b.acceleration, "{label}");
        // (one uninitialised entry each without the fused interaction)
        let fused = a.density_rate == b.density_rate && a.predicted_pressure == b.predicted_pressure;
        assert!(fused || !model.fused(), "{label}");
        assert_eq!(a.record, b.record, "{label}");
        assert_eq!(exact.pipeline.health().unwrap(), roomy.pipeline.health().unwrap(), "seed {seed}");
        // and a state of another count goes in only after the count is set
        let mut fewer = a.clone();
        fewer.position.pop();
        assert!(roomy.pipeline.restore_carried(&fewer).is_err(), "seed {seed}");
        assert!(roomy.pipeline.set_particle_count(roomy.pipeline.capacity() + 1).is_err(), "seed {seed}");
    }
}

#[test]
fn ghost_particles_are_left_out_of_the_health() {
    let (mut rng, seed) = seeded();
    let scene = models().remove(2);
    let model = Model::new(&scene);
    let mut p = random_particles(&mut rng, &scene, &model, 600);
    let fluid: Vec<usize> = (0..p.position.len()).filter(|&i| !p.boundary[i]).collect();
    // the fastest particle and one outside the domain are ghosts: another rank's
    p.velocity[fluid[0]] = [40.0, 0.0, 0.0];
    p.position[fluid[1]][0] = scene.domain.max[0] + 0.1;
    let mut placed = place(&model, &p, &[], tuning());
    let mut state = placed.pipeline.carried().unwrap();
    state.particle_id[0] |= super::GHOST_ID;
    state.particle_id[1] |= super::GHOST_ID;
    placed.pipeline.restore_carried(&state).unwrap();
    placed.pipeline.find_neighbours(false).unwrap();
    placed.pipeline.compute_forces(false).unwrap();
    let health = placed.pipeline.health().unwrap();
    let velocity = placed.pipeline.read(|b| &b.state.velocity).unwrap();
    let ids = placed.pipeline.read(|b| &b.state.particle_id).unwrap();
    let own = |i: &usize| ids[*i] & super::GHOST_ID == 0;
    let norm = |v: &Float4| ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt();
    let speed = (0..fluid.len()).filter(own).map(|i| norm(&velocity[i])).fold(0.0, f64::max);
    assert_eq!((0..fluid.len()).filter(own).count(), fluid.len() - 2, "seed {seed}");
    assert_eq!(health.escaped, 0, "seed {seed}");
    // f32 lengths: 1e-6 relative
    assert!((health.max_speed - speed).abs() <= 1e-6 * speed && speed < 40.0, "seed {seed}: {health:?}");
}

#[test]
fn a_particle_whose_pressure_alone_is_not_finite_is_counted() {
    let (mut rng, seed) = seeded();
    // the continuity model with unclamped Tait: a negative carried density has a NaN pressure (powr)
    let mut scene = models().remove(3);
    if let Some(EquationOfState::Tait { clamp_negative, .. }) = &mut scene.physics.equation_of_state {
        *clamp_negative = false;
    }
    let model = Model::new(&scene);
    let n = 500;
    let mut p = random_particles(&mut rng, &scene, &model, n);
    // alone in the empty upper part of the box (y periodic: the fluid fills
    // y < 0.36 of 0.6, the support radius is 0.1): its acceleration is g, finite
    let lone = (0..n).find(|&i| !p.boundary[i]).unwrap();
    p.position[lone][1] = 0.48;
    p.density[lone] = -1.0;
    let mut placed = place(&model, &p, &[], tuning());
    placed.pipeline.find_neighbours(false).unwrap();
    placed.pipeline.compute_forces(false).unwrap();
    let pressure = placed.pipeline.read(|b| &b.pressure).unwrap();
    let nf = placed.fluid_count();
    assert_eq!(pressure[..nf].iter().filter(|x| !x.is_finite()).count(), 1, "seed {seed}");
    assert_eq!(placed.pipeline.health().unwrap().non_finite, 1, "seed {seed}");
}

#[test]
fn a_restored_snapshot_is_the_state_saved_whatever_moved_and_sorted_since() {
    let (mut rng, seed) = seeded();
    // summation (density recomputed, not saved) and continuity (density
    // carried, saved), the snapshot on the device and in host memory
    let scenes = [models().remove(1), with_search(models().remove(3), SEARCHES[1])];
    for (scene, placement) in scenes.into_iter().flat_map(|s| [(s.clone(), Placement::Device), (s, Placement::Host)]) {
        let model = Model::new(&scene);
        let p = random_particles(&mut rng, &scene, &model, 900);
        let mut placed = place(&model, &p, &[], tuning());
        let pipeline = &mut placed.pipeline;
        pipeline.find_neighbours(false).unwrap();
        pipeline.compute_forces(false).unwrap();
        pipeline.write_record(&record_with_dt(0.01)).unwrap();
        let saved = (pipeline.read_state().unwrap(), pipeline.read(|b| &b.state.density).unwrap());
        let mut snapshot = pipeline.new_snapshot(placement).unwrap();
        pipeline.save_state(&mut snapshot).unwrap();
        // move, re-sort (a new order, the other ping-pong buffers) and move again
        for _ in 0..2 {
            pipeline.integrate().unwrap();
            pipeline.find_neighbours(true).unwrap();
            pipeline.compute_forces(true).unwrap();
        }
        let moved = pipeline.read_state().unwrap();
        assert_ne!(moved.position, saved.0.position, "seed {seed}: nothing moved");
        pipeline.write_record(&StepRecord::start()).unwrap();
        pipeline.restore_state(&snapshot).unwrap();
        let restored = pipeline.read_state().unwrap();
        assert_eq!(restored.position, saved.0.position, "seed {seed}");
        assert_eq!(restored.velocity, saved.0.velocity, "seed {seed}");
        assert_eq!(restored.particle_id, saved.0.particle_id, "seed {seed}");
        assert_eq!(pipeline.read_record().unwrap(), record_with_dt(0.01), "seed {seed}: the record");
        if let DensityMethod::Continuity { .. } = model.density {
            assert_eq!(pipeline.read(|b| &b.state.density).unwrap(), saved.1, "seed {seed}");
        }
        // and the step from it is the step from the saved state
        pipeline.find_neighbours(false).unwrap();
        pipeline.compute_forces(false).unwrap();
        assert_eq!(pipeline.read(|b| &b.state.density).unwrap(), saved.1, "seed {seed}: density recomputed");
    }
}

#[test]
fn integrate_pushes_particles_out_of_box_obstacles_like_the_reference() {
    let (mut rng, seed) = seeded();
    let scene = models().remove(2);
    let model = Model::new(&scene);
    let floor = model.wall_min[1];
    // a free-standing box, and one standing on the floor (as SPHERIC test 2's):
    // a particle by its foot must leave through a side, never into the floor
    for obstacle in [[[0.4, 0.1, 0.1], [0.6, 0.3, 0.3]], [[0.4, floor, 0.1], [0.6, 0.3, 0.3]]] {
        let corner = |c: [f64; 3]| Float4::new(c[0] as f32, c[1] as f32, c[2] as f32, 0.0);
        let n = 600;
        let mut p = Particles::default();
        for _ in 0..n {
            // just outside or inside the obstacle, moving in every direction
            let x = [
                obstacle[0][0] - 0.05 + 0.3 * rng.random::<f64>(),
                obstacle[0][1].max(0.05) - 0.05 + 0.3 * rng.random::<f64>(),
                obstacle[0][2] - 0.05 + 0.3 * rng.random::<f64>(),
            ];
            p.position.push(x);
            p.velocity.push([0.0; 3].map(|_| rng.random_range(-3.0..3.0)));
            p.mass.push(model.particle_mass);
            p.boundary.push(false);
            p.density.push(model.rest_density);
        }
        let placed = place(&model, &p, &[corner(obstacle[0]), corner(obstacle[1])], tuning());
        let mut pipeline = placed.pipeline;
        // no forces: zero the acceleration buffer by hand, then move
        let zeros = vec![Float4::new(0.0, 0.0, 0.0, 0.0); n];
        pipeline.write_acceleration(&zeros).unwrap();
        let dt = 0.01;
        pipeline.write_record(&record_with_dt(dt)).unwrap();
        pipeline.integrate().unwrap();
        let state = pipeline.read_state().unwrap();
        let mut moved = rounded(&p);
        reference::integrate(&model, &mut moved, &vec![[0.0; 3]; n], dt, &[obstacle]);
        let mut pushed = 0;
        for i in 0..n {
            for a in 0..3 {
                let (x, v) = (state.position[i][a] as f64, state.velocity[i][a] as f64);
                assert!((x - moved.position[i][a]).abs() < 1e-5, "seed {seed}: position {i} axis {a}");
                assert!((v - moved.velocity[i][a]).abs() < 1e-5, "seed {seed}: velocity {i} axis {a}");
            }
            let inside = (0..3).all(|a| moved.position[i][a] > obstacle[0][a] && moved.position[i][a] < obstacle[1][a]);
            assert!(!inside, "seed {seed}: particle {i} ended inside the obstacle {obstacle:?}");
            assert!(moved.position[i][1] >= floor, "seed {seed}: particle {i} pushed into the floor");
            pushed += (moved.velocity[i] != rounded(&p).velocity[i]) as usize;
        }
        assert!(pushed > 10, "seed {seed}: only {pushed} particles met the obstacle {obstacle:?}");
    }
}

/// DFSPH's models: Wendland and the cubic spline, 3D and 2D, walls of
/// boundary particles, a physical viscosity (its acceleration is what the
/// density solve starts from).
fn dfsph_models() -> Vec<Scene> {
    let dfsph = |mut scene: Scene| {
        scene.physics.pressure =
            PressureSolver::Dfsph { density_tolerance: 1e-3, divergence_tolerance: 1e-2, max_iterations: 50 };
        scene.physics.equation_of_state = None;
        scene.physics.walls = Walls::BoundaryParticles { layers: 3, slip: Slip::Free };
        scene.physics.time_step = TimeStep::Adaptive { cfl: 0.4, max: 0.01 };
        scene
    };
    let tait =
        EquationOfState::Tait { speed_of_sound: 30.0, gamma: 7.0, clamp_negative: false, background_pressure: 0.0 };
    vec![
        dfsph(scene(KernelChoice::Wendland, tait, Viscosity::Morris { dynamic_viscosity: 5.0 }, Periodic::default())),
        dfsph(planar(scene(
            KernelChoice::CubicSpline,
            tait,
            Viscosity::None,
            Periodic { x: true, y: false, z: false },
        ))),
        dfsph(planar(scene(
            KernelChoice::Wendland,
            tait,
            Viscosity::Morris { dynamic_viscosity: 5.0 },
            Periodic::default(),
        ))),
    ]
}

/// A DFSPH model's jittered lattice (3% heavier: most of it compressed, for
/// the solver to work on) placed on the device, its neighbours found and
/// its factor computed, with the reference's sorted particles, neighbours,
/// densities and factors.
struct DfsphCase {
    label: String,
    scene: Scene,
    model: Model,
    placed: Placed,
    sorted: Particles,
    neighbours: Vec<Vec<usize>>,
    density: Vec<f64>,
    alpha: Vec<f64>,
}

fn dfsph_cases(rng: &mut StdRng, seed: u64) -> Vec<DfsphCase> {
    let mut cases = Vec::new();
    for (index, base) in dfsph_models().into_iter().enumerate() {
        for search in SEARCHES {
            let scene = with_search(base.clone(), search);
            let label = format!(
                "seed {seed}, DFSPH {}D {:?}, {:?} {:?}",
                scene.dimensions, scene.physics.kernel, search.0, search.1
            );
            let tuning = Tuning { interleaved_neighbours: index % 2 == 1, ..tuning() };
            let model = Model::new(&scene);
            let mut p = jittered_lattice(rng, &scene, &model);
            for (mass, _) in p.mass.iter_mut().zip(&p.boundary).filter(|(_, b)| !**b) {
                *mass *= 1.03;
            }
            let mut placed = place(&model, &p, &[], tuning);
            placed.pipeline.find_neighbours(false).unwrap();
            placed.pipeline.compute_forces(false).unwrap();
            let sorted = placed.sorted_reference(&p);
            let neighbours = reference::neighbours(&model.grid, &sorted.position, model.kernel.support_radius);
            let (density, alpha) = reference::dfsph::factor(&model, &sorted, &neighbours);
            cases.push(DfsphCase { label, scene, model, placed, sorted, neighbours, density, alpha });
        }
    }
    cases
}

#[test]
fn a_restored_snapshot_puts_back_dfsphs_carried_stiffness() {
    // a retried step warm-starts from the last kept step's stiffness, not
    // from the failed attempt's (which a diverging solve may have inflated)
    let (mut rng, seed) = seeded();
    let case = dfsph_cases(&mut rng, seed).swap_remove(0);
    let DfsphCase { label, mut placed, .. } = case;
    let pipeline = &mut placed.pipeline;
    let mut state = pipeline.carried().unwrap();
    for k in state.carried_stiffness.iter_mut() {
        *k = rng.random_range(0.0..50.0);
    }
    let two_steps = |pipeline: &mut Pipeline| {
        for _ in 0..2 {
            pipeline.integrate().unwrap();
            pipeline.find_neighbours(true).unwrap();
            pipeline.compute_forces(true).unwrap();
        }
        (pipeline.read(|b| &b.carried_stiffness).unwrap(), pipeline.read_state().unwrap().position)
    };
    for placement in [Placement::Device, Placement::Host] {
        // the carried state, its neighbour search and its factors, as a resumed run has them
        pipeline.restore_carried(&state).unwrap();
        pipeline.find_neighbours(false).unwrap();
        pipeline.restore_carried(&state).unwrap();
        pipeline.compute_forces(false).unwrap();
        pipeline.write_record(&record_with_dt(2e-3)).unwrap();
        let mut snapshot = pipeline.new_snapshot(placement).unwrap();
        pipeline.save_state(&mut snapshot).unwrap();
        let first = two_steps(pipeline);
        assert_ne!(first.0, state.carried_stiffness, "{label}: the solves kept nothing");
        pipeline.restore_state(&snapshot).unwrap();
        assert_eq!(pipeline.read(|b| &b.carried_stiffness).unwrap(), state.carried_stiffness, "{label} {placement:?}");
        // and the steps from it are the steps taken the first time, to the bit
        pipeline.find_neighbours(false).unwrap();
        pipeline.compute_forces(false).unwrap();
        assert_eq!(two_steps(pipeline), first, "{label} {placement:?}: the retried steps");
    }
}

#[test]
fn dfsph_divergence_solve_warm_starts_where_the_flow_compresses_and_leaves_particles_short_of_neighbours_alone() {
    let (mut rng, seed) = seeded();
    for case in dfsph_cases(&mut rng, seed) {
        let DfsphCase { label, model, mut placed, sorted, neighbours, density, alpha, .. } = case;
        let nf = placed.fluid_count();
        // the last step's totals: random, of the size of one iteration's stiffness
        let dt = 2e-3;
        let (error, kappa) = reference::dfsph::stiffness(&model, &sorted, &neighbours, (&density, &alpha), dt, true);
        let scale = kappa[..nf].iter().sum::<f64>() / nf as f64;
        let carried: Vec<f64> = (0..sorted.position.len())
            .map(|i| if sorted.boundary[i] { 0.0 } else { scale * rng.random_range(0.0..2.0) })
            .collect();
        let mut state = placed.pipeline.carried().unwrap();
        for (i, &id) in state.particle_id.iter().enumerate() {
            state.carried_stiffness[2 * id as usize + 1] = carried[i] as f32;
        }
        placed.pipeline.restore_carried(&state).unwrap();
        // the warm start, then one iteration, on the lattice's random velocities
        let warm = reference::dfsph::warm_start(&model, &sorted, &neighbours, (&density, &alpha), &carried, dt, true);
        let mut started = sorted.clone();
        started.velocity = reference::dfsph::velocity(&model, &sorted, &neighbours, &density, &warm, dt);
        let (error1, kappa1) = reference::dfsph::stiffness(&model, &started, &neighbours, (&density, &alpha), dt, true);
        placed.pipeline.write_record(&record_with_dt(dt)).unwrap();
        placed.pipeline.set_solver_budget(Some(super::dfsph::Budgets::both(1)));
        placed.pipeline.compute_forces(true).unwrap();
        let wide = |v: Vec<f32>| -> Vec<f64> { v.iter().map(|&k| k as f64).collect() };
        let got = wide(placed.pipeline.read(|b| &b.stiffness).unwrap());
        let got_total = wide(placed.pipeline.read(|b| &b.stiffness_total).unwrap());
        let rate = reference::continuity_rate(&model, &started, &neighbours);
        let least = model.dfsph_min_neighbours() as usize;
        let (mut deficient, mut solved, mut left_cold) = (0, 0, 0);
        for i in 0..nf {
            let slack = 2e-3 * dt * rate[i].abs() + 1e-6;
            let tolerance = slack * alpha[i] / (dt * dt) + 1e-3 * kappa1[i];
            assert!((got[i] - kappa1[i]).abs() <= tolerance, "{label}: stiffness {i}: {} vs {}", got[i], kappa1[i]);
            let total = warm[i] + kappa1[i];
            assert!(
                (got_total[i] - total).abs() <= tolerance + 1e-6 * warm[i],
                "{label}: total {i}: {} vs {total} (warm start {})",
                got_total[i],
                warm[i]
            );
            if neighbours[i].len() < least {
                assert_eq!(got[i], 0.0, "{label}: particle {i} has {} neighbours", neighbours[i].len());
                deficient += (dt * rate[i] > 0.0) as usize;
            } else {
                solved += (error1[i] > 0.0) as usize;
            }
            left_cold += (error[i] == 0.0 && carried[i] > 0.0) as usize;
        }
        assert!(
            deficient > 0 && solved > nf / 10 && left_cold > nf / 10,
            "{label}: {deficient} deficient, {solved} solved, {left_cold} not warm-started: a test of nothing"
        );
    }
}

#[test]
fn dfsph_factor_and_one_solver_iteration_match_the_reference() {
    let (mut rng, seed) = seeded();
    for case in dfsph_cases(&mut rng, seed) {
        let DfsphCase { label, scene, model, mut placed, sorted, neighbours, density, alpha } = case;
        let nf = placed.fluid_count();
        {
            let got_density = placed.pipeline.read(|b| &b.state.density).unwrap();
            let got_alpha = placed.pipeline.read(|b| &b.factor).unwrap();
            for i in 0..nf {
                // f32 sums of ~100 terms: 1e-5 of the density; alpha's sums of gradients 1e-3
                assert!((got_density[i] as f64 - density[i]).abs() <= 1e-5 * density[i], "{label}: density {i}");
                assert!(
                    (got_alpha[i] as f64 - alpha[i]).abs() <= 1e-3 * alpha[i],
                    "{label}: alpha {i}: {} vs {}",
                    got_alpha[i],
                    alpha[i]
                );
            }
            // the other accelerations only: the pressure is the solver's
            let want = reference::acceleration(&model, &sorted, &neighbours, &density, &vec![0.0; density.len()]);
            let acceleration = read_vectors(&placed.pipeline, |b| b.acceleration());
            assert!(worst_error(&acceleration[..nf], &want[..nf]) < 1e-3, "{label}: acceleration");

            // one iteration of the density solve over dt, from v* = v + dt a
            let dt = 2e-3;
            placed.pipeline.write_record(&record_with_dt(dt)).unwrap();
            placed.pipeline.set_solver_budget(Some(super::dfsph::Budgets::both(1)));
            placed.pipeline.integrate().unwrap();
            let mut predicted = sorted.clone();
            for i in 0..nf {
                for a in 0..3 {
                    predicted.velocity[i][a] = sorted.velocity[i][a] as f32 as f64 + dt * acceleration[i][a];
                }
            }
            let rate = reference::continuity_rate(&model, &predicted, &neighbours);
            let (error, kappa) =
                reference::dfsph::stiffness(&model, &predicted, &neighbours, (&density, &alpha), dt, false);
            let got_kappa: Vec<f64> =
                placed.pipeline.read(|b| &b.stiffness).unwrap().iter().map(|&k| k as f64).collect();
            let mut excess = 0;
            for i in 0..nf {
                // the error's f32 rounding: of the density and of the rate's sum
                let slack = 2e-5 * density[i] + 2e-3 * dt * rate[i].abs() + 1e-6;
                let tolerance = slack * alpha[i] / (dt * dt) + 1e-3 * kappa[i];
                assert!(
                    (got_kappa[i] - kappa[i]).abs() <= tolerance,
                    "{label}: stiffness {i}: {} vs {}",
                    got_kappa[i],
                    kappa[i]
                );
                excess += (error[i] > 0.0) as usize;
            }
            assert!(excess > nf / 10, "{label}: only {excess} of {nf} particles compressed: a test of nothing");
            // the velocity change of the stiffness the device found
            let state = placed.pipeline.read_state().unwrap();
            let want = reference::dfsph::velocity(&model, &predicted, &neighbours, &density, &got_kappa, dt);
            // (but of the particles integrate's backstop stops at a wall's face this step)
            let stopped = |i: usize| {
                (0..scene.dimensions as usize).any(|a| {
                    let x = sorted.position[i][a] + dt * want[i][a];
                    !model.grid.periodic[a] && (x < model.wall_min[a] || x > model.wall_max[a])
                })
            };
            let kept: Vec<usize> = (0..nf).filter(|&i| !stopped(i)).collect();
            let change = |v: &[[f64; 3]]| -> Vec<[f64; 3]> {
                kept.iter().map(|&i| [0, 1, 2].map(|a| v[i][a] - predicted.velocity[i][a])).collect()
            };
            let got_v: Vec<[f64; 3]> = state.velocity.iter().map(|v| [v[0] as f64, v[1] as f64, v[2] as f64]).collect();
            let err = worst_error(&change(&got_v), &change(&want));
            assert!(err < 1e-3, "{label}: velocity change error {err}");
            // the mean error the check kernel found, and the iteration it counted
            let record = placed.pipeline.read_record().unwrap();
            let mean = error[..nf].iter().sum::<f64>() / nf as f64 / model.rest_density;
            assert!(
                (record.solve_error as f64 - mean).abs() <= 1e-3 * mean + 1e-7,
                "{label}: mean error {} vs {mean}",
                record.solve_error
            );
            assert_eq!(record.solve_iterations, 1, "{label}");
            assert_eq!(
                record.solve_short,
                (record.solve_done == 0) as u32,
                "{label}: an unfinished solve is marked short"
            );
        }
    }
}

#[test]
fn the_wall_terms_take_the_velocity_relative_to_a_moving_wall() {
    let (mut rng, seed) = seeded();
    // the models whose wall terms see the velocity: continuity's density rate
    // and Riemann term (separate and fused), and the no-slip wall viscosity
    let moved: Vec<Scene> = models()
        .into_iter()
        .filter(|s| {
            s.physics.density != DensityMethod::Summation
                || matches!(s.physics.walls, Walls::BoundaryParticles { slip: Slip::NoSlip, .. })
        })
        .collect();
    assert!(moved.len() >= 3, "{} models", moved.len());
    for (index, mut scene) in moved.into_iter().enumerate() {
        // every boundary particle belongs to one body moving at `v` (its box
        // far from the particles), set moving a microsecond before t = 0:
        // velocities are left continuous, and it has moved by under 1e-6 m
        let v = [0.7, -0.4, if scene.dimensions == 2 { 0.0 } else { 0.3 }];
        let corner = [0.9, 0.5, if scene.dimensions == 2 { 0.0 } else { 0.4 }];
        scene.obstacles = vec![Obstacle {
            min: corner,
            max: corner.map(|x| x + 0.05),
            motion: Some(Motion::Linear { velocity: v, start: -1e-6, stop: 10.0 }),
        }];
        scene.physics.walls = match scene.physics.walls {
            Walls::Reflect { .. } => Walls::BoundaryParticles { layers: 2, slip: Slip::Free },
            walls => walls,
        };
        let label = format!("seed {seed}, model {index} ({:?}, {:?})", scene.physics.density, scene.physics.walls);
        let model = Model::new(&scene);
        assert!(model.moving_bodies);
        let p = jittered_lattice(&mut rng, &scene, &model);
        let n = p.position.len();
        let fluid: Vec<usize> = (0..n).filter(|&i| !p.boundary[i]).collect();
        let boundary: Vec<usize> = (0..n).filter(|&i| p.boundary[i]).collect();
        let position: Vec<Float4> = boundary.iter().map(|&i| f4(p.position[i], p.mass[i])).collect();
        let wall: Vec<Float4> =
            boundary.iter().map(|&i| f4([p.wall[i][0], p.wall[i][1], p.wall[i][2]], p.wall[i][3])).collect();
        let body = vec![1u32; boundary.len()];
        let obstacles = [f4(corner, 0.0), f4(corner.map(|x| x + 0.05), 0.0)];
        let motion: Vec<Float4> =
            Model::motion_records(&scene).0.into_iter().map(|m| Float4::new(m[0], m[1], m[2], m[3])).collect();
        let set = BoundarySet {
            position: &position,
            wall: &wall,
            body: &body,
            obstacles: &obstacles,
            motion: &motion,
            ..BoundarySet::default()
        };
        let pipeline = Pipeline::new(opencl(), &model, fluid.len(), set, tuning()).unwrap();
        let mut placed = Placed { pipeline, fluid, boundary };
        placed.upload(&p);
        let nf = placed.fluid_count();
        placed.pipeline.find_neighbours(false).unwrap();
        placed.pipeline.compute_forces(false).unwrap();
        let mut sorted = placed.sorted_reference(&p);
        for k in nf..sorted.position.len() {
            sorted.velocity[k] = v;
        }
        let stored = read_vectors(&placed.pipeline, |b| &b.boundary_velocity);
        assert!(
            stored[..sorted.position.len() - nf].iter().all(|w| (0..3).all(|a| (w[a] - v[a]).abs() < 1e-6)),
            "{label}: wall velocities"
        );
        let neighbours = reference::neighbours(&model.grid, &sorted.position, model.kernel.support_radius);
        let (density, pressure) = reference::density_pressure(&model, &sorted, &neighbours, 0.0);
        let want = reference::acceleration(&model, &sorted, &neighbours, &density, &pressure);
        let got = read_vectors(&placed.pipeline, |b| b.acceleration());
        let err = worst_error(&got[..nf], &want[..nf]);
        assert!(err < 1e-3, "{label}: acceleration error {err}");
        // the same wall at rest gives other forces: the test sees the velocity
        let mut still = sorted.clone();
        for k in nf..still.position.len() {
            still.velocity[k] = [0.0; 3];
        }
        let at_rest = reference::acceleration(&model, &still, &neighbours, &density, &pressure);
        assert!(worst_error(&at_rest[..nf], &want[..nf]) > 1e-2, "{label}: the wall's velocity changes nothing");
        if let DensityMethod::Continuity { .. } = model.density {
            let want = reference::density_rate(&model, &sorted, &neighbours);
            check_density_rate(&advanced_rate(&mut placed.pipeline, &sorted, nf), &want[..nf], &label);
        }
    }
}
