//! Every wgpu call of fmfray lives in this module (feature `gpu`).
//!
//! * [`GpuContext`]: adapter and device, chosen honouring `WGPU_BACKEND` and
//!   `WGPU_ADAPTER_NAME` (a name that matches nothing is an error, not a panic).
//! * [`PanelForcesGpu`]: the `shaders/panel_forces.wgsl` pipelines and a mesh uploaded in chunks
//!   that fit one storage binding; sweeps batches of attitudes and reads back only per-attitude
//!   totals (per-panel fields only when asked).

use crate::aero::PanelSums;
use crate::database::{rows_from_sums, AngleGrid, Case, Row};
use crate::error::{Error, Result};
use crate::frames::FlowAngles;
use crate::gsi::PanelLaw;
use crate::kernels::panel_forces::workgroups_for;
use crate::layout::*;
use crate::mesh::Panels;
use crate::shadow::LitPanel;
use glam::DVec3;
use std::sync::Arc;
use std::time::{Duration, Instant};
use wgpu::util::DeviceExt;

pub mod rays;
pub use rays::RaysGpu;

/// The wgpu version this module is written against (for callers that inspect adapters).
pub use wgpu;

/// The WGSL source of the panel-force kernels.
pub const PANEL_FORCES_WGSL: &str = include_str!("../../shaders/panel_forces.wgsl");

/// A wgpu device and queue with what was chosen and why.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description.
    pub info: wgpu::AdapterInfo,
    /// The device limits in force.
    pub limits: wgpu::Limits,
    /// `shaders/raytrace.wgsl`'s pipelines, compiled on first use and shared by every BVH
    /// uploaded on this device (dumping rebuilds its shadows per array angle).
    ray_pipelines: std::sync::OnceLock<std::result::Result<[wgpu::ComputePipeline; 3], String>>,
}

impl GpuContext {
    /// Picks an adapter (honouring `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`) and opens a device.
    /// Errors, never panics, when none is usable.
    pub fn new() -> Result<Self> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Self> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(want) => {
                let adapters = instance.enumerate_adapters(backends).await;
                let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
                let lower = want.to_lowercase();
                adapters.into_iter().find(|a| a.get_info().name.to_lowercase().contains(&lower)).ok_or_else(|| {
                    Error::Gpu(format!(
                        "WGPU_ADAPTER_NAME={want:?} matches no adapter (found: {}); unset it or pick one of those",
                        if names.is_empty() { "none".to_string() } else { names.join(", ") }
                    ))
                })?
            }
            Err(_) => instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    ..Default::default()
                })
                .await
                .map_err(|e| {
                    Error::Gpu(format!(
                        "no GPU adapter found ({e}); WGPU_BACKEND={:?}",
                        std::env::var("WGPU_BACKEND").ok()
                    ))
                })?,
        };
        let info = adapter.get_info();
        if !adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        {
            return Err(Error::Gpu(format!(
                "adapter {} ({:?}) has no compute shaders",
                info.name, info.backend
            )));
        }
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("fmf.device"),
                required_limits: limits.clone(),
                ..Default::default()
            })
            .await
            .map_err(|e| Error::Gpu(format!("could not open {}: {e}", info.name)))?;
        // Errors are caught by error scopes around each operation; anything else is reported.
        device.on_uncaptured_error(Arc::new(|e: wgpu::Error| {
            eprintln!("fmfray: GPU error: {e}")
        }));
        Ok(Self {
            device,
            queue,
            info,
            limits,
            ray_pipelines: std::sync::OnceLock::new(),
        })
    }

    /// One line naming the adapter, for stderr.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {} {})",
            self.info.name,
            self.info.backend,
            self.info.device_type,
            self.info.driver,
            self.info.driver_info
        )
    }

    /// Largest storage binding \[bytes\].
    pub fn max_binding(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }

    /// Compiles the WGSL `source` (`file` for messages) and creates one compute pipeline per
    /// entry point, each with its automatic layout, in the order given.
    fn pipelines(
        &self,
        file: &str,
        source: &str,
        entries: &[&str],
    ) -> Result<Vec<wgpu::ComputePipeline>> {
        let d = &self.device;
        let module = self.scoped(&format!("compiling {file}"), || {
            d.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(file),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        })?;
        entries
            .iter()
            .map(|entry| {
                self.scoped(&format!("creating pipeline {entry}"), || {
                    d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some(&format!("fmf.{entry}")),
                        layout: None,
                        module: &module,
                        entry_point: Some(entry),
                        compilation_options: Default::default(),
                        cache: None,
                    })
                })
            })
            .collect()
    }

    fn scoped<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let v = pollster::block_on(val.pop());
        let o = pollster::block_on(oom.pop());
        if let Some(e) = o {
            return Err(Error::Gpu(format!(
                "out of GPU memory while {what} ({e}); use `backend` cpu or a smaller mesh"
            )));
        }
        if let Some(e) = v {
            return Err(Error::Gpu(format!("{what}: {e}")));
        }
        Ok(out)
    }

    fn wait(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))
    }
}

/// The lit panels of a range of attitudes (`None` where all are lit).
pub type LitBatch<'a> =
    dyn Fn(std::ops::Range<usize>) -> Result<Vec<Option<Vec<LitPanel>>>> + Sync + 'a;

/// Wall-clock stages of a GPU sweep.
#[derive(Clone, Copy, Debug, Default)]
pub struct GpuTiming {
    /// Mesh and material upload (buffer creation and transfer).
    pub upload: Duration,
    /// Kernel dispatch until the device is idle.
    pub dispatch: Duration,
    /// Mapping and copying back the totals.
    pub readback: Duration,
    /// Computing the shadow data of the attitudes (on the CPU or a ray device).
    pub shadow: Duration,
}

struct Chunk {
    n_panels: u32,
    panels: wgpu::Buffer,
    params: wgpu::Buffer,
    totals: wgpu::Buffer,
    /// First panel index of this chunk in the mesh.
    first: usize,
}

/// The panel-force kernels bound to one uploaded mesh (panels relative to one reference point).
pub struct PanelForcesGpu<'c> {
    ctx: &'c GpuContext,
    forces: wgpu::ComputePipeline,
    reduce: wgpu::ComputePipeline,
    chunks: Vec<Chunk>,
    materials: wgpu::Buffer,
    dummy_read: wgpu::Buffer,
    dummy_write: wgpu::Buffer,
    max_batch: usize,
    /// Panel centroids relative to the reference point (for lit input defaults), f32.
    panel_arms: Vec<[f32; 3]>,
    ref_point: DVec3,
    /// Time spent uploading.
    pub upload_time: Duration,
}

impl<'c> PanelForcesGpu<'c> {
    /// Compiles the kernels and uploads `panels` (split into chunks of at most `max_chunk_panels`,
    /// or what one storage binding holds) and one [`GpuMaterial`] per law.
    pub fn new(
        ctx: &'c GpuContext,
        panels: &Panels,
        laws: &[PanelLaw],
        ref_point_body: DVec3,
        max_chunk_panels: Option<usize>,
    ) -> Result<Self> {
        let t0 = Instant::now();
        let d = &ctx.device;
        let [forces, reduce]: [wgpu::ComputePipeline; 2] = ctx
            .pipelines(
                "shaders/panel_forces.wgsl",
                PANEL_FORCES_WGSL,
                &["panel_forces", "reduce_sums"],
            )?
            .try_into()
            .map_err(|_| Error::Gpu("pipeline count".into()))?;
        let binding = ctx.max_binding();
        let per_binding = (binding / size_of::<GpuPanel>() as u64) as usize;
        let chunk_len = max_chunk_panels
            .unwrap_or(per_binding)
            .clamp(1, per_binding);
        // Attitudes per batch: the partials of one batch must fit one binding too.
        let per_att = u64::from(MAX_WORKGROUPS_PER_ATTITUDE) * size_of::<GpuSums>() as u64;
        let max_batch = ((binding.min(128 << 20) / per_att) as usize).clamp(1, 4096);
        let gpu_panels: Vec<GpuPanel> = panels
            .panels
            .iter()
            .map(|p| GpuPanel::from_panel(p, ref_point_body))
            .collect();
        let mats: Vec<GpuMaterial> = laws
            .iter()
            .map(GpuMaterial::from_law)
            .collect::<Result<_>>()?;
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let (chunks, materials, (dummy_read, dummy_write)) = ctx.scoped(
            &format!(
                "uploading {} panels ({:.1} MB)",
                gpu_panels.len(),
                (gpu_panels.len() * 32) as f64 / 1e6
            ),
            || {
                let chunks: Vec<Chunk> = gpu_panels
                    .chunks(chunk_len)
                    .enumerate()
                    .map(|(k, c)| Chunk {
                        n_panels: c.len() as u32,
                        panels: d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("fmf.panels"),
                            contents: bytemuck::cast_slice(c),
                            usage: storage,
                        }),
                        params: d.create_buffer(&wgpu::BufferDescriptor {
                            label: Some("fmf.params"),
                            size: size_of::<ParamsUniform>() as u64,
                            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                            mapped_at_creation: false,
                        }),
                        totals: d.create_buffer(&wgpu::BufferDescriptor {
                            label: Some("fmf.totals"),
                            size: (max_batch * size_of::<GpuSums>()) as u64,
                            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                            mapped_at_creation: false,
                        }),
                        first: k * chunk_len,
                    })
                    .collect();
                let materials = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("fmf.materials"),
                    contents: bytemuck::cast_slice(&mats),
                    usage: storage,
                });
                let unused = |label| {
                    d.create_buffer(&wgpu::BufferDescriptor {
                        label: Some(label),
                        size: 64,
                        usage: wgpu::BufferUsages::STORAGE,
                        mapped_at_creation: false,
                    })
                };
                (
                    chunks,
                    materials,
                    (unused("fmf.unused_lit"), unused("fmf.unused_panel_out")),
                )
            },
        )?;
        ctx.queue.submit([]);
        ctx.wait()?;
        let panel_arms = gpu_panels.iter().map(|p| p.centroid).collect();
        Ok(Self {
            ctx,
            forces,
            reduce,
            chunks,
            materials,
            dummy_read,
            dummy_write,
            max_batch,
            panel_arms,
            ref_point: ref_point_body,
            upload_time: t0.elapsed(),
        })
    }

    /// Number of chunks the mesh was split into.
    pub fn n_chunks(&self) -> usize {
        self.chunks.len()
    }

    /// Force/moment sums (over `q`) for each gas direction `flow_dirs` (body frame), about the
    /// reference point given at upload. `lit(range)` gives the lit panels of attitudes `range`
    /// (`None`: all lit), as [`crate::shadow::ShadowMethod::lit_many`] does.
    pub fn sums(
        &self,
        flow_dirs: &[DVec3],
        lit: &LitBatch<'_>,
    ) -> Result<(Vec<PanelSums>, GpuTiming)> {
        let mut timing = GpuTiming {
            upload: self.upload_time,
            ..Default::default()
        };
        let mut out = Vec::with_capacity(flow_dirs.len());
        let n_total: usize = self.chunks.iter().map(|c| c.n_panels as usize).sum();
        let max_chunk = self
            .chunks
            .iter()
            .map(|c| c.n_panels as u64)
            .max()
            .unwrap_or(1);
        let lit_batch = ((self.ctx.max_binding() / (max_chunk * size_of::<GpuLit>() as u64))
            as usize)
            .clamp(1, self.max_batch);
        let mut start = 0;
        while start < flow_dirs.len() {
            // The first attitude's shadow data decides the batch size (lit buffers are per
            // attitude × panel); the rest of the batch's shadow data is computed in parallel.
            let t_shadow = Instant::now();
            let first = lit(start..start + 1)?.pop().flatten();
            let window = if first.is_some() {
                lit_batch
            } else {
                self.max_batch
            };
            let mut end = (start + window).min(flow_dirs.len());
            let rest = if end > start + 1 {
                lit(start + 1..end)?
            } else {
                Vec::new()
            };
            timing.shadow += t_shadow.elapsed();
            let mut lits = Vec::with_capacity(end - start);
            lits.push(first);
            lits.extend(rest);
            if let Some(v) = lits.iter().flatten().find(|v| v.len() != n_total) {
                return Err(Error::Gpu(format!(
                    "shadow method returned {} lit panels for {n_total} panels",
                    v.len()
                )));
            }
            // A method that mixes all-lit and shadowed attitudes: keep the lit buffer in bounds.
            if lits.len() > lit_batch && lits.iter().any(Option::is_some) {
                lits.truncate(lit_batch);
                end = start + lit_batch;
            }
            let use_lit = lits.iter().any(Option::is_some);
            let (sums, t) =
                self.batch(&flow_dirs[start..end], use_lit.then_some(&lits[..]), false)?;
            timing.dispatch += t.dispatch;
            timing.readback += t.readback;
            out.extend(sums.0);
            start = end;
        }
        Ok((out, timing))
    }

    /// Per-panel fields (traction, `c_p`, `c_τ`, `γ`) at one gas direction, all panels lit.
    pub fn panel_fields(&self, flow_dir: DVec3) -> Result<Vec<GpuPanelOut>> {
        Ok(self.batch(&[flow_dir], None, true)?.0 .1)
    }

    #[expect(
        clippy::type_complexity,
        reason = "private helper returning sums and optional fields"
    )]
    fn batch(
        &self,
        dirs: &[DVec3],
        lits: Option<&[Option<Vec<LitPanel>>]>,
        want_fields: bool,
    ) -> Result<((Vec<PanelSums>, Vec<GpuPanelOut>), GpuTiming)> {
        let ctx = self.ctx;
        let d = &ctx.device;
        let n_att = dirs.len();
        let atts: Vec<GpuAttitude> = dirs.iter().map(|&u| GpuAttitude::new(u)).collect();
        let t0 = Instant::now();
        let staging_size = (self.chunks.len() * n_att * size_of::<GpuSums>()) as u64;
        let fields_size = if want_fields {
            (self
                .chunks
                .iter()
                .map(|c| c.n_panels as usize)
                .sum::<usize>()
                * size_of::<GpuPanelOut>()) as u64
        } else {
            0
        };
        let (staging, fields_staging) = ctx.scoped(
            "running panel_forces",
            || -> Result<(wgpu::Buffer, Option<wgpu::Buffer>)> {
                let att_buf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("fmf.attitudes"),
                    contents: bytemuck::cast_slice(&atts),
                    usage: wgpu::BufferUsages::STORAGE,
                });
                let n_wg_max = self
                    .chunks
                    .iter()
                    .map(|c| workgroups_for(c.n_panels))
                    .max()
                    .unwrap_or(1) as usize;
                let partials = d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("fmf.partials"),
                    size: (n_att * n_wg_max * size_of::<GpuSums>()) as u64,
                    usage: wgpu::BufferUsages::STORAGE,
                    mapped_at_creation: false,
                });
                let staging = d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("fmf.readback"),
                    size: staging_size,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let fields_staging = want_fields.then(|| {
                    d.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("fmf.fields_readback"),
                        size: fields_size,
                        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    })
                });
                let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("fmf.sweep"),
                });
                for (ci, c) in self.chunks.iter().enumerate() {
                    let n_wg = workgroups_for(c.n_panels);
                    let mut flags = 0;
                    let lit_buf = lits.map(|ls| {
                        flags |= FLAG_LIT;
                        let n = c.n_panels as usize;
                        let mut data = Vec::with_capacity(n_att * n);
                        for l in ls {
                            match l {
                                Some(v) => {
                                    data.extend(v[c.first..c.first + n].iter().map(|p| GpuLit {
                                        centroid:
                                            (p.centroid - self.ref_point).as_vec3().to_array(),
                                        fraction: p.fraction as f32,
                                    }))
                                }
                                None => {
                                    data.extend(self.panel_arms[c.first..c.first + n].iter().map(
                                        |&a| GpuLit {
                                            centroid: a,
                                            fraction: 1.0,
                                        },
                                    ))
                                }
                            }
                        }
                        d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("fmf.lit"),
                            contents: bytemuck::cast_slice(&data),
                            usage: wgpu::BufferUsages::STORAGE,
                        })
                    });
                    let out_buf = want_fields.then(|| {
                        flags |= FLAG_PANEL_OUT;
                        d.create_buffer(&wgpu::BufferDescriptor {
                            label: Some("fmf.panel_out"),
                            size: (c.n_panels as usize * size_of::<GpuPanelOut>()) as u64,
                            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                            mapped_at_creation: false,
                        })
                    });
                    let params = ParamsUniform {
                        n_panels: c.n_panels,
                        n_attitudes: n_att as u32,
                        n_workgroups: n_wg,
                        flags,
                    };
                    ctx.queue
                        .write_buffer(&c.params, 0, bytemuck::bytes_of(&params));
                    fn entry(i: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
                        wgpu::BindGroupEntry {
                            binding: i,
                            resource: b.as_entire_binding(),
                        }
                    }
                    let bg_forces = d.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("fmf.panel_forces"),
                        layout: &self.forces.get_bind_group_layout(0),
                        entries: &[
                            entry(0, &c.params),
                            entry(1, &c.panels),
                            entry(2, &self.materials),
                            entry(3, &att_buf),
                            entry(4, lit_buf.as_ref().unwrap_or(&self.dummy_read)),
                            entry(5, &partials),
                            entry(6, out_buf.as_ref().unwrap_or(&self.dummy_write)),
                        ],
                    });
                    let bg_reduce = d.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("fmf.reduce_sums"),
                        layout: &self.reduce.get_bind_group_layout(0),
                        entries: &[
                            entry(0, &c.params),
                            entry(5, &partials),
                            entry(7, &c.totals),
                        ],
                    });
                    {
                        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                            label: Some("fmf.panel_forces"),
                            timestamp_writes: None,
                        });
                        pass.set_pipeline(&self.forces);
                        pass.set_bind_group(0, &bg_forces, &[]);
                        pass.dispatch_workgroups(n_wg, (n_att as u32).div_ceil(ATT_TILE), 1);
                    }
                    {
                        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                            label: Some("fmf.reduce_sums"),
                            timestamp_writes: None,
                        });
                        pass.set_pipeline(&self.reduce);
                        pass.set_bind_group(0, &bg_reduce, &[]);
                        pass.dispatch_workgroups(n_att as u32, 1, 1);
                    }
                    let bytes = (n_att * size_of::<GpuSums>()) as u64;
                    enc.copy_buffer_to_buffer(&c.totals, 0, &staging, ci as u64 * bytes, bytes);
                    if let (Some(ob), Some(fs)) = (&out_buf, &fields_staging) {
                        let b = (c.n_panels as usize * size_of::<GpuPanelOut>()) as u64;
                        enc.copy_buffer_to_buffer(
                            ob,
                            0,
                            fs,
                            (c.first * size_of::<GpuPanelOut>()) as u64,
                            b,
                        );
                    }
                }
                ctx.queue.submit([enc.finish()]);
                Ok((staging, fields_staging))
            },
        )??;
        ctx.wait()?;
        let t1 = Instant::now();
        let totals: Vec<GpuSums> = read_buffer(ctx, &staging)?;
        let fields: Vec<GpuPanelOut> = match &fields_staging {
            Some(b) => read_buffer(ctx, b)?,
            None => Vec::new(),
        };
        let t2 = Instant::now();
        // Chunks are added in f64.
        let sums = (0..n_att)
            .map(|a| {
                (0..self.chunks.len()).fold(PanelSums::default(), |acc, ci| {
                    acc + PanelSums::from_gpu(&totals[ci * n_att + a])
                })
            })
            .collect();
        Ok((
            (sums, fields),
            GpuTiming {
                upload: Duration::ZERO,
                dispatch: t1 - t0,
                readback: t2 - t1,
                shadow: Duration::ZERO,
            },
        ))
    }
}

/// Maps a `MAP_READ` buffer and copies it out as `T`s (the view is dropped before unmapping).
fn read_buffer<T: bytemuck::Pod>(ctx: &GpuContext, buf: &wgpu::Buffer) -> Result<Vec<T>> {
    let (tx, rx) = std::sync::mpsc::channel();
    buf.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    rx.recv()
        .map_err(|_| Error::Gpu("readback callback never ran".into()))?
        .map_err(|e| Error::Gpu(format!("mapping the readback buffer: {e}")))?;
    let data = {
        let view = buf
            .get_mapped_range(..)
            .map_err(|e| Error::Gpu(format!("reading back: {e}")))?;
        bytemuck::cast_slice(&view).to_vec()
    };
    buf.unmap();
    Ok(data)
}

/// Runs a sweep of `case` over `grid` on the GPU: uploads the mesh once, evaluates every
/// attitude in batches, and returns the rows with the stage times.
pub fn sweep(
    ctx: &GpuContext,
    case: &Case<'_>,
    grid: &AngleGrid,
    max_chunk_panels: Option<usize>,
) -> Result<(Vec<Row>, GpuTiming)> {
    sweep_with_progress(ctx, case, grid, max_chunk_panels, &|_| {})
}

/// [`sweep`], calling `progress` with the number of attitudes whose shadow data are ready.
pub fn sweep_with_progress(
    ctx: &GpuContext,
    case: &Case<'_>,
    grid: &AngleGrid,
    max_chunk_panels: Option<usize>,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<(Vec<Row>, GpuTiming)> {
    let engine = PanelForcesGpu::new(
        ctx,
        case.panels,
        &case.laws,
        DVec3::from_array(case.reference.point_body),
        max_chunk_panels,
    )?;
    let dirs: Vec<DVec3> = grid
        .attitudes()
        .iter()
        .map(|&(a, b)| FlowAngles::from_degrees(a, b).flow_dir_body())
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let (sums, timing) = engine.sums(&dirs, &|r: std::ops::Range<usize>| {
        crate::interrupt::check()?;
        let n = r.len();
        let lit = case.shadow.lit_many(case.panels, &dirs[r]);
        progress(done.fetch_add(n, std::sync::atomic::Ordering::Relaxed) + n);
        lit
    })?;
    Ok((rows_from_sums(grid, &sums, &case.reference), timing))
}

/// The WGSL source of the shadow-map kernel.
pub const SHADOW_MAP_WGSL: &str = include_str!("../../shaders/shadow_map.wgsl");

/// The shadow-map rasteriser on the GPU (`shaders/shadow_map.wgsl`).
pub struct ShadowMapGpu {
    ctx: Arc<GpuContext>,
    pipeline: wgpu::ComputePipeline,
}

impl ShadowMapGpu {
    /// Compiles the kernel on `ctx`.
    pub fn new(ctx: Arc<GpuContext>) -> Result<Self> {
        let pipeline = ctx
            .pipelines("shaders/shadow_map.wgsl", SHADOW_MAP_WGSL, &["shadow_map"])?
            .remove(0);
        Ok(Self { ctx, pipeline })
    }
}

impl crate::shadow::shadow_map::Rasteriser for ShadowMapGpu {
    fn rasterise(&self, tris: &[MapTri], res: [u32; 2]) -> Result<Vec<MapCounts>> {
        let ctx = &self.ctx;
        let d = &ctx.device;
        let pixels = u64::from(res[0]) * u64::from(res[1]) * 4;
        let tri_bytes = size_of_val(tris) as u64;
        if pixels > ctx.max_binding() || tri_bytes > ctx.max_binding() {
            return Err(Error::Gpu(format!(
                "shadow map of {}×{} pixels and {} triangles exceeds the GPU's {} MB storage binding; lower `map_res` or use `backend` cpu",
                res[0],
                res[1],
                tris.len(),
                ctx.max_binding() >> 20
            )));
        }
        let staging = ctx.scoped("running shadow_map", || {
            let tri_buf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("fmf.map_tris"),
                contents: bytemuck::cast_slice(tris),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let px = |label| {
                d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: pixels,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            };
            let (depth, ids) = (px("fmf.map_depth"), px("fmf.map_ids"));
            let count_bytes = (tris.len().max(1) * size_of::<MapCounts>()) as u64;
            let counts = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("fmf.map_counts"),
                size: count_bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let staging = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("fmf.map_readback"),
                size: count_bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let groups = (tris.len() as u32).div_ceil(64).max(1);
            let (gx, gy) = (groups.min(65_535), groups.div_ceil(65_535));
            let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("fmf.shadow_map"),
            });
            enc.clear_buffer(&depth, 0, None);
            enc.clear_buffer(&ids, 0, None);
            for pass_index in 0..3u32 {
                let params = MapParamsUniform {
                    n_tris: tris.len() as u32,
                    res_x: res[0],
                    res_y: res[1],
                    pass: pass_index,
                };
                let pbuf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("fmf.map_params"),
                    contents: bytemuck::bytes_of(&params),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                let entries = [
                    (0, &pbuf),
                    (1, &tri_buf),
                    (2, &depth),
                    (3, &ids),
                    (4, &counts),
                ]
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i,
                    resource: b.as_entire_binding(),
                });
                let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("fmf.shadow_map"),
                    layout: &self.pipeline.get_bind_group_layout(0),
                    entries: &entries,
                });
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("fmf.shadow_map"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bg, &[]);
                pass.dispatch_workgroups(gx, gy, 1);
            }
            enc.copy_buffer_to_buffer(&counts, 0, &staging, 0, count_bytes);
            ctx.queue.submit([enc.finish()]);
            staging
        })?;
        ctx.wait()?;
        let mut out: Vec<MapCounts> = read_buffer(ctx, &staging)?;
        out.truncate(tris.len());
        Ok(out)
    }

    fn name(&self) -> String {
        format!("gpu: {}", self.ctx.info.name)
    }
}
