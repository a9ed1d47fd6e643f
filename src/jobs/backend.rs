//! Where a job computes: the f64 reference path on the CPU, or the WGSL kernels on a wgpu device
//! (docs/physics.md §5; the GPU paths are checked against the f64 one by tests/gpu_parity.rs).

use crate::error::{Error, Result};
use crate::shadow::ShadowKind;

/// The backend a job asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackendChoice {
    /// The f64 reference path.
    Cpu,
    /// Any GPU adapter (a software one too); an error without one.
    Gpu,
    /// A hardware GPU when there is one, else the CPU.
    #[default]
    Auto,
}

impl BackendChoice {
    /// Its name: `cpu`, `gpu`, `auto`.
    pub fn name(self) -> &'static str {
        match self {
            BackendChoice::Cpu => "cpu",
            BackendChoice::Gpu => "gpu",
            BackendChoice::Auto => "auto",
        }
    }
}

impl std::str::FromStr for BackendChoice {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "cpu" => Ok(BackendChoice::Cpu),
            "gpu" => Ok(BackendChoice::Gpu),
            "auto" => Ok(BackendChoice::Auto),
            other => Err(Error::parameter("backend", other, "cpu, gpu or auto")),
        }
    }
}

/// The compute backend of a run.
pub enum Backend {
    /// The f64 reference path on the CPU.
    Cpu,
    /// The WGSL kernels on a wgpu device.
    #[cfg(feature = "gpu")]
    Gpu(std::sync::Arc<crate::gpu::GpuContext>),
}

/// A chosen backend and the one line that says why (for the caller to show, or not).
pub struct Chosen {
    /// The backend.
    pub backend: Backend,
    /// What was chosen and why (`backend gpu: …`, or the reason for falling back to the CPU);
    /// `None` for an explicit `cpu`.
    pub notice: Option<String>,
}

/// Resolves a choice: `gpu` fails without a usable adapter, `auto` falls back to the CPU when
/// there is none or only a software one (lavapipe/llvmpipe, which shares the CPU cores and
/// computes in f32).
pub fn choose(choice: BackendChoice) -> Result<Chosen> {
    let name = choice.name();
    match choice {
        BackendChoice::Cpu => Ok(Chosen {
            backend: Backend::Cpu,
            notice: None,
        }),
        BackendChoice::Gpu | BackendChoice::Auto => {
            #[cfg(feature = "gpu")]
            {
                let auto = choice == BackendChoice::Auto;
                match context() {
                    Ok(ctx) if auto && ctx.info.device_type == crate::gpu::wgpu::DeviceType::Cpu => {
                        Ok(Chosen {
                            backend: Backend::Cpu,
                            notice: Some(format!(
                                "only a software GPU adapter ({}) is available; using the CPU (f64 reference), which is faster and exact here (`backend` gpu uses it anyway)",
                                ctx.info.name
                            )),
                        })
                    }
                    Ok(ctx) => Ok(Chosen {
                        notice: Some(format!("backend gpu: {}", ctx.describe())),
                        backend: Backend::Gpu(ctx),
                    }),
                    Err(e)
                        if auto && !matches!(&e, Error::Gpu(m) if m.contains("WGPU_ADAPTER_NAME")) =>
                    {
                        Ok(Chosen {
                            backend: Backend::Cpu,
                            notice: Some(format!(
                                "no usable GPU ({e}); using the CPU (f64 reference)"
                            )),
                        })
                    }
                    Err(e) => Err(Error::Gpu(
                        format!("{e} (`backend` {name}); use `backend` cpu to run on the CPU")
                            .replace("GPU: ", ""),
                    )),
                }
            }
            #[cfg(not(feature = "gpu"))]
            {
                if choice == BackendChoice::Gpu {
                    Err(Error::Gpu("this fmfray was built without the `gpu` feature; rebuild with default features or use `backend` cpu".into()))
                } else {
                    let _ = name;
                    Ok(Chosen {
                        backend: Backend::Cpu,
                        notice: Some(
                            "built without the `gpu` feature; using the CPU (f64 reference)".into(),
                        ),
                    })
                }
            }
        }
    }
}

/// The process's GPU context, opened on first use and kept (an adapter probe and a device cost
/// tens of milliseconds; a Python session makes many calls): the device, or why there is none.
#[cfg(feature = "gpu")]
fn context() -> Result<std::sync::Arc<crate::gpu::GpuContext>> {
    static CONTEXT: std::sync::OnceLock<
        std::result::Result<std::sync::Arc<crate::gpu::GpuContext>, String>,
    > = std::sync::OnceLock::new();
    CONTEXT
        .get_or_init(|| {
            crate::gpu::GpuContext::new()
                .map(std::sync::Arc::new)
                .map_err(|e| match e {
                    Error::Gpu(m) => m,
                    e => e.to_string(),
                })
        })
        .clone()
        .map_err(Error::Gpu)
}

/// The shadow methods' device for `backend`: the GPU rasteriser for `map` and the GPU BVH for
/// `raycast` when the backend is a GPU, the CPU paths otherwise.
pub fn accel(backend: &Backend, kind: ShadowKind) -> Result<crate::shadow::Accel<'static>> {
    #[cfg(feature = "gpu")]
    if let Backend::Gpu(ctx) = backend {
        return Ok(match kind {
            ShadowKind::Map => crate::shadow::Accel {
                raster: Some(Box::new(crate::gpu::ShadowMapGpu::new(ctx.clone())?)),
                rays: None,
            },
            ShadowKind::Raycast => {
                let ctx = ctx.clone();
                let open = move |bvh: std::sync::Arc<crate::bvh::Bvh>| -> Result<Box<dyn crate::rays::RayDevice>> {
                    Ok(Box::new(crate::gpu::RaysGpu::new(ctx.clone(), &bvh)?))
                };
                crate::shadow::Accel {
                    raster: None,
                    rays: Some(Box::new(open)),
                }
            }
            _ => Default::default(),
        });
    }
    let _ = (backend, kind);
    Ok(Default::default())
}
