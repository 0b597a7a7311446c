//! Loading weights trained elsewhere: PyTorch checkpoints (`.pth`, `.pt`) and safetensors
//! files, for a network of the same architecture as one of this crate's models.
//!
//! The file is read with `burn-store`, and its tensor names go through a name map before they
//! are matched against the model's parameter paths (`encoder.layers.0.weight`,
//! `time_embed.bias`, `head.layers.2.weight`, …):
//!
//! 1. the caller's regex remaps ([`ForeignOptions::remaps`]), applied in order to the names as
//!    they stand in the file, so a user writes patterns against what they see there;
//! 2. the built-in PyTorch conventions ([`ForeignOptions::pytorch_names`], see
//!    [`PYTORCH_CONVENTIONS`]): the `module.` prefix of `DataParallel`, an `nn.Sequential` in
//!    place of our `layers` list, an embedding written as `Sequential(Linear, SiLU)`;
//! 3. contiguous indices ([`ForeignOptions::contiguous_indices`]): an `nn.Sequential` with
//!    activations between its linear layers numbers them 0, 2, 4, …, our lists number 0, 1, 2.
//!
//! Layout: PyTorch's `nn.Linear` stores its weight as `[out, in]` and burn's as `[in, out]`, so
//! with [`ForeignOptions::pytorch_layout`] (the default) every linear weight is transposed by
//! burn-store's PyTorch adapter, and a `Conv1d` weight of kernel size 1 (`[out, in, 1]`, the usual
//! way PointNet code writes a shared per-point layer) is read as the linear weight it is. Floats
//! of any width are cast to `f32`, the precision the networks compute in.
//!
//! Loading is strict by default: a parameter with no tensor, a tensor no parameter takes, two
//! tensors mapped to one parameter, or a shape that does not fit are errors naming the
//! parameter, the tensor's name in the file, and the file.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use burn::prelude::*;
use burn::tensor::DType;
use burn_store::burn_pack::Tensor as PackTensor;
use burn_store::{
    ApplyError, FloatCastAdapter, IdentityAdapter, KeyRemapper, ModuleAdapter, ModuleContext,
    ModuleSnapshot, ModuleStore, PyTorchToBurnAdapter, PytorchStore, SafetensorsStore, bridge,
    map_indices_contiguous,
};
use serde::{Deserialize, Serialize};

use super::checkpoint::{LearnedModel, io_error, parse_meta};
use super::error::PriorError;

/// The built-in renames from common PyTorch naming to this crate's parameter paths, as
/// `(regex, replacement)` pairs applied in order after the caller's own remaps.
///
/// They only touch names that cannot be ours already, so they are harmless on a file that
/// uses our paths verbatim.
pub const PYTORCH_CONVENTIONS: &[(&str, &str)] = &[
    // `nn.DataParallel` / `DistributedDataParallel` save the wrapped model under `module.`.
    (r"^module\.", ""),
    // An `nn.Sequential` stored directly as the encoder or head: `encoder.0.weight`.
    (r"^(encoder|head)\.(\d+)\.", "$1.layers.$2."),
    // A `Sequential(Linear, SiLU)` embedding: `time_embed.0.weight`.
    (r"^(time_embed|sample_embed|pose_embed)\.0\.", "$1."),
];

/// The container formats [`load_foreign`] reads, told apart by the file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForeignFormat {
    /// A PyTorch checkpoint written by `torch.save` (`.pth`, `.pt`).
    Pytorch,
    /// A safetensors file (`.safetensors`).
    Safetensors,
}

impl ForeignFormat {
    /// The format of `path` by its extension (case-insensitive), `None` for any other file.
    pub fn of_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "pth" | "pt" => Some(ForeignFormat::Pytorch),
            "safetensors" => Some(ForeignFormat::Safetensors),
            _ => None,
        }
    }
}

/// One user-supplied rename: every match of the regex `from` in a tensor name is replaced by
/// `to` (which may use `$1`-style capture groups).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Remap {
    /// The pattern, in the `regex` crate's syntax.
    pub from: String,
    /// The replacement.
    pub to: String,
}

impl Remap {
    /// A rename of `from` (a regex) to `to`.
    pub fn new(from: impl Into<String>, to: impl Into<String>) -> Self {
        Self {
            from: from.into(),
            to: to.into(),
        }
    }
}

/// How [`load_foreign`] reads and maps a foreign file. The defaults suit a PyTorch state dict
/// of the same architecture; they are also what a `"foreign"` section of a model description
/// falls back to for any field it leaves out.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct ForeignOptions {
    /// The entry the weights sit under (`"model"`, `"state_dict"`, …). For a PyTorch file it is
    /// a key of the pickled root dictionary; a safetensors file is flat, so there it selects the
    /// tensors named `<key>.…` and strips that prefix.
    pub top_level_key: Option<String>,
    /// Renames applied, in order, to the names as they stand in the file.
    pub remaps: Vec<Remap>,
    /// Apply [`PYTORCH_CONVENTIONS`] after `remaps`.
    pub pytorch_names: bool,
    /// Renumber list indices contiguously (`0, 2, 4` → `0, 1, 2`) after renaming.
    pub contiguous_indices: bool,
    /// The file holds linear weights as `[out, in]` (PyTorch); `false` for files already in
    /// burn's `[in, out]` layout.
    pub pytorch_layout: bool,
    /// Leave parameters the file does not provide at their fresh initialisation instead of
    /// failing. Off by default: a half-loaded network samples garbage without any other sign.
    pub allow_missing: bool,
    /// Ignore tensors no parameter takes (optimiser state, extra heads) instead of failing.
    pub allow_unused: bool,
}

impl Default for ForeignOptions {
    fn default() -> Self {
        Self {
            top_level_key: None,
            remaps: Vec::new(),
            pytorch_names: true,
            contiguous_indices: true,
            pytorch_layout: true,
            allow_missing: false,
            allow_unused: false,
        }
    }
}

impl ForeignOptions {
    /// These options with the weights read from under `key`.
    pub fn with_top_level_key(mut self, key: impl Into<String>) -> Self {
        self.top_level_key = Some(key.into());
        self
    }

    /// These options with one more rename of `from` (a regex) to `to`.
    pub fn with_remap(mut self, from: impl Into<String>, to: impl Into<String>) -> Self {
        self.remaps.push(Remap::new(from, to));
        self
    }

    /// The remaps to run, user ones first; an invalid pattern is an error naming it.
    fn remapper(&self) -> Result<KeyRemapper, PriorError> {
        let mut remapper = KeyRemapper::new();
        for remap in &self.remaps {
            remapper = remapper
                .add_pattern(&remap.from, remap.to.clone())
                .map_err(|e| {
                    PriorError::InvalidConfig(format!(
                        "foreign weights: remap pattern `{}` is not a regex: {e}",
                        remap.from
                    ))
                })?;
        }
        if self.pytorch_names {
            for &(from, to) in PYTORCH_CONVENTIONS {
                remapper = remapper
                    .add_pattern(from, to)
                    .expect("built-in patterns are valid regexes");
            }
        }
        Ok(remapper)
    }
}

/// Loads a foreign checkpoint into a model of type `M` built from `config`, on the inference
/// device. See the [module documentation](self) for the formats and the name map.
pub fn load_foreign<M: LearnedModel>(
    path: impl AsRef<Path>,
    config: &M::Config,
    options: &ForeignOptions,
) -> Result<M, PriorError> {
    load_foreign_on::<M>(path.as_ref(), config, options, &super::inference_device())
}

/// [`load_foreign`] onto a chosen device (e.g. the training device, to fine-tune).
pub fn load_foreign_on<M: LearnedModel>(
    path: &Path,
    config: &M::Config,
    options: &ForeignOptions,
    device: &Device,
) -> Result<M, PriorError> {
    let mismatch = |message: String| PriorError::Mismatch {
        path: path.to_path_buf(),
        expected: M::KIND.name().into(),
        message,
    };
    let format = ForeignFormat::of_path(path).ok_or_else(|| {
        mismatch("not a foreign checkpoint: expected a .pth, .pt or .safetensors file".into())
    })?;
    if !path.is_file() {
        return Err(PriorError::Io {
            path: path.to_path_buf(),
            message: "no such weight file".into(),
        });
    }
    let remapper = options.remapper()?;
    let raw = read_tensors(path, format, options.top_level_key.as_deref()).map_err(mismatch)?;
    if raw.is_empty() {
        return Err(mismatch("the file holds no tensors".into()));
    }
    let original_shapes: HashMap<String, Vec<usize>> = raw
        .iter()
        .map(|t| (t.name.clone(), t.shape.to_vec()))
        .collect();

    // Track each mapped name back to the file's own name: errors should show both, since the
    // user knows the file's names and the model knows only its own.
    let (tensors, renamed) = remapper.remap(raw);
    let mut origin: HashMap<String, String> = renamed.into_iter().collect();
    let tensors = if options.contiguous_indices {
        let (tensors, renumbered) = map_indices_contiguous(tensors);
        let mut composed = HashMap::with_capacity(renumbered.len());
        for (new, old) in renumbered {
            let source = origin.get(&old).cloned().unwrap_or(old);
            composed.insert(new, source);
        }
        origin.extend(composed);
        tensors
    } else {
        tensors
    };
    let origin_of = |name: &str| {
        origin
            .get(name)
            .cloned()
            .unwrap_or_else(|| name.to_string())
    };

    let mut seen: BTreeMap<&str, String> = BTreeMap::new();
    for t in &tensors {
        if let Some(first) = seen.insert(&t.name, origin_of(&t.name)) {
            return Err(mismatch(format!(
                "tensors `{first}` and `{}` both map to parameter `{}`; add a remap that tells them apart",
                origin_of(&t.name),
                t.name
            )));
        }
    }

    // Seed 0: every parameter is overwritten (or, with `allow_missing`, knowingly left fresh).
    let mut model = M::build(config, 0, device)?;
    let adapter: Box<dyn ModuleAdapter> = if options.pytorch_layout {
        Box::new(
            KernelOneConv
                .chain(PyTorchToBurnAdapter)
                .chain(FloatCastAdapter::to(DType::F32)),
        )
    } else {
        Box::new(IdentityAdapter.chain(FloatCastAdapter::to(DType::F32)))
    };
    // burn-store's entry point (named in full: `Module` has methods of its own).
    let result = ModuleSnapshot::apply(&mut model, tensors, None, Some(adapter), true);

    if let Some(error) = result.errors.first() {
        let more = match result.errors.len() {
            1 => String::new(),
            n => format!(" (and {} more)", n - 1),
        };
        let message = match error {
            ApplyError::ShapeMismatch {
                path: param,
                expected,
                ..
            } => {
                let source = origin_of(param);
                let found = original_shapes
                    .get(&source)
                    .map_or_else(|| "?".into(), |s| format!("{s:?}"));
                let layout = if options.pytorch_layout {
                    "PyTorch [out, in]"
                } else {
                    "burn [in, out]"
                };
                format!(
                    "parameter `{param}` has shape {:?} (burn layout) but tensor `{source}` holds {found} \
                     (read as {layout} layout){more}",
                    expected.to_vec()
                )
            }
            ApplyError::DTypeMismatch {
                path: param,
                expected,
                found,
            } => format!(
                "parameter `{param}` takes {expected:?} but tensor `{}` is {found:?}{more}",
                origin_of(param)
            ),
            ApplyError::AdapterError {
                path: param,
                message,
            }
            | ApplyError::LoadError {
                path: param,
                message,
            } => {
                format!(
                    "parameter `{param}` (tensor `{}`): {message}{more}",
                    origin_of(param)
                )
            }
        };
        return Err(mismatch(message));
    }
    if !options.allow_missing && !result.missing.is_empty() {
        let names: Vec<&str> = result.missing.iter().map(|(p, _)| p.as_str()).collect();
        let unused = if result.unused.is_empty() {
            String::new()
        } else {
            format!(
                "; tensors left over after the name map: {}",
                list(&result.unused, &origin_of)
            )
        };
        return Err(mismatch(format!(
            "no tensor for parameter{} {}{unused}",
            if names.len() == 1 { "" } else { "s" },
            quoted(&names)
        )));
    }
    if !options.allow_unused && !result.unused.is_empty() {
        return Err(mismatch(format!(
            "tensor{} {} match{} no parameter of the model (allow_unused ignores them)",
            if result.unused.len() == 1 { "" } else { "s" },
            list(&result.unused, &origin_of),
            if result.unused.len() == 1 { "es" } else { "" },
        )));
    }
    Ok(model)
}

/// Loads the foreign checkpoint `weights` described by the JSON model description `meta`
/// (the `kind` + `config` file `steer2grasp train` writes), with loader options taken from its
/// optional `"foreign"` object, e.g. `"foreign": {"top_level_key": "model"}`.
pub fn load_foreign_described<M: LearnedModel>(
    weights: &Path,
    meta: &Path,
    device: &Device,
) -> Result<(M, M::Config), PriorError> {
    let text = std::fs::read_to_string(meta).map_err(|e| io_error(meta, e))?;
    let config = parse_meta::<M>(&text, meta)?;
    let probe: serde_json::Value = serde_json::from_str(&text).map_err(|e| io_error(meta, e))?;
    let options = match probe.get("foreign") {
        None => ForeignOptions::default(),
        Some(value) => serde_json::from_value(value.clone()).map_err(|e| PriorError::Mismatch {
            path: meta.to_path_buf(),
            expected: M::KIND.name().into(),
            message: format!("unreadable \"foreign\" loader options: {e}"),
        })?,
    };
    let model = load_foreign_on::<M>(weights, &config, &options, device)?;
    Ok((model, config))
}

/// The tensors of `path` under their names in the file (after `top_level_key`), still lazy:
/// bytes are read when the model takes them.
fn read_tensors(
    path: &Path,
    format: ForeignFormat,
    top_level_key: Option<&str>,
) -> Result<Vec<PackTensor>, String> {
    match format {
        ForeignFormat::Pytorch => {
            // Renumbering is done by us after our own renames, not by the store before them.
            let mut store = PytorchStore::from_file(path).map_indices_contiguous(false);
            if let Some(key) = top_level_key {
                store = store.with_top_level_key(key);
            }
            let tensors = store
                .get_all_tensors()
                .map_err(|e| format!("not a readable PyTorch checkpoint: {e}"))?;
            Ok(tensors.values().cloned().collect())
        }
        ForeignFormat::Safetensors => {
            let mut store = SafetensorsStore::from_file(PathBuf::from(path));
            let tensors = store
                .get_all_tensors()
                .map_err(|e| format!("not a readable safetensors file: {e}"))?;
            let tensors: Vec<PackTensor> = tensors.values().cloned().collect();
            let Some(key) = top_level_key else {
                return Ok(tensors);
            };
            let prefix = format!("{key}.");
            let selected: Vec<PackTensor> = tensors
                .iter()
                .filter_map(|t| {
                    let rest = t.name.strip_prefix(&prefix)?;
                    let mut t = t.clone();
                    t.name = rest.to_string();
                    Some(t)
                })
                .collect();
            if selected.is_empty() {
                let mut firsts: Vec<&str> = tensors
                    .iter()
                    .filter_map(|t| t.name.split('.').next())
                    .collect();
                firsts.dedup();
                return Err(format!(
                    "no tensor is named `{prefix}…` (top-level names: {})",
                    quoted(&firsts)
                ));
            }
            Ok(selected)
        }
    }
}

/// Reads a PyTorch `Conv1d` weight of kernel size 1, `[out, in, 1]`, as the `[out, in]` linear
/// weight it is equivalent to; runs before the transpose. Only for weights that land in a burn
/// `Linear`, so a genuine 3-d parameter elsewhere still meets the shape check.
#[derive(Clone, Copy, Debug)]
struct KernelOneConv;

impl ModuleAdapter for KernelOneConv {
    fn adapt(&self, tensor: PackTensor, ctx: ModuleContext<'_>) -> PackTensor {
        let is_linear_weight =
            ctx.module_type() == Some("Struct:Linear") && tensor.name.ends_with(".weight");
        let dims = tensor.shape.to_vec();
        if !is_linear_weight || dims.len() != 3 || dims[2] != 1 {
            return tensor;
        }
        let (name, dtype) = (tensor.name.clone(), tensor.dtype);
        let shape = [dims[0], dims[1]];
        // Dropping a trailing unit axis leaves the row-major bytes as they are.
        bridge::map_data(
            tensor,
            name,
            dtype,
            Shape::from(shape.to_vec()),
            move |data| TensorData::from_bytes_vec(data.as_bytes().to_vec(), shape, data.dtype()),
        )
    }

    fn clone_box(&self) -> Box<dyn ModuleAdapter> {
        Box::new(*self)
    }
}

/// `a`, `b`, … (at most eight names, then a count).
fn quoted(names: &[&str]) -> String {
    const SHOWN: usize = 8;
    let mut out: Vec<String> = names.iter().take(SHOWN).map(|n| format!("`{n}`")).collect();
    if names.len() > SHOWN {
        out.push(format!("… {} more", names.len() - SHOWN));
    }
    out.join(", ")
}

/// Mapped names shown as `file name (→ mapped name)` where the map changed them.
fn list(mapped: &[String], origin_of: &dyn Fn(&str) -> String) -> String {
    let shown: Vec<String> = mapped
        .iter()
        .map(|m| {
            let source = origin_of(m);
            if source == *m {
                source
            } else {
                format!("{source} (→ {m})")
            }
        })
        .collect();
    let refs: Vec<&str> = shown.iter().map(String::as_str).collect();
    quoted(&refs)
}

#[cfg(test)]
mod tests;
