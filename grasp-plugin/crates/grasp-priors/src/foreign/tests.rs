//! Unit tests of the parent module.

use std::io::Write;

use burn_store::BurnToPyTorchAdapter;

use super::*;
use crate::config::PointNetConfig;
use crate::{Discriminator, DiscriminatorConfig, EpsNet, GraspGenConfig, Weights};

/// One tensor as a foreign file stores it: name, shape, row-major `f32` values.
type Entry = (String, Vec<usize>, Vec<f32>);

fn tiny_graspgen() -> GraspGenConfig {
    GraspGenConfig {
        pointnet: PointNetConfig {
            widths: vec![8, 16],
        },
        time_features: 8,
        time_dim: 8,
        sample_dim: 8,
        head: vec![16, 16],
        ..GraspGenConfig::default()
    }
}

fn tiny_discriminator() -> DiscriminatorConfig {
    DiscriminatorConfig {
        pointnet: PointNetConfig {
            widths: vec![8, 16],
        },
        pose_dim: 8,
        head: vec![16],
        kappa: 5.0,
        local: None,
    }
}

/// The model's parameters in PyTorch layout (`[out, in]` linear weights), under our names.
fn pytorch_entries<M: Module>(model: &M) -> Vec<Entry> {
    ModuleSnapshot::collect(model, None, Some(Box::new(BurnToPyTorchAdapter)), true)
        .into_iter()
        .map(|t| {
            let data = bridge::to_data(&t).unwrap();
            (
                t.name.clone(),
                t.shape.to_vec(),
                data.try_to_vec::<f32>().unwrap(),
            )
        })
        .collect()
}

/// How a PyTorch port of these networks would name its parameters: wrapped in
/// `DataParallel`, `nn.Sequential` lists with an activation after every linear layer
/// (indices 0, 2, 4, …), embeddings as `Sequential(Linear, SiLU)`.
fn pytorch_name(ours: &str) -> String {
    let parts: Vec<&str> = ours.split('.').collect();
    let theirs = match parts.as_slice() {
        [list @ ("encoder" | "head"), "layers", i, p] => {
            format!("{list}.{}.{p}", 2 * i.parse::<usize>().unwrap())
        }
        [emb, p] => format!("{emb}.0.{p}"),
        _ => panic!("unexpected parameter path {ours}"),
    };
    format!("module.{theirs}")
}

fn write_safetensors(path: &Path, entries: &[Entry]) {
    let mut header = serde_json::Map::new();
    let mut offset = 0usize;
    for (name, shape, values) in entries {
        let end = offset + 4 * values.len();
        header.insert(
            name.clone(),
            serde_json::json!({"dtype": "F32", "shape": shape, "data_offsets": [offset, end]}),
        );
        offset = end;
    }
    let mut header = serde_json::to_vec(&header).unwrap();
    // The format aligns the data section to 8 bytes, padding the header with spaces.
    while !header.len().is_multiple_of(8) {
        header.push(b' ');
    }
    let mut file = std::fs::File::create(path).unwrap();
    file.write_all(&(header.len() as u64).to_le_bytes())
        .unwrap();
    file.write_all(&header).unwrap();
    for (_, _, values) in entries {
        for v in values {
            file.write_all(&v.to_le_bytes()).unwrap();
        }
    }
}

/// A protocol-2 pickle of what `torch.save({key: state_dict})` writes (or of the bare
/// state dict without `key`): an `OrderedDict` of `_rebuild_tensor_v2` calls whose storages
/// are persistent ids `("storage", torch.FloatStorage, "<i>", "cpu", numel)`.
fn state_dict_pickle(entries: &[Entry], key: Option<&str>) -> Vec<u8> {
    fn text(out: &mut Vec<u8>, s: &str) {
        out.push(b'X');
        out.extend((s.len() as u32).to_le_bytes());
        out.extend(s.as_bytes());
    }
    fn int(out: &mut Vec<u8>, v: usize) {
        out.push(b'J');
        out.extend((v as i32).to_le_bytes());
    }
    fn ints(out: &mut Vec<u8>, vs: &[usize]) {
        out.push(b'(');
        vs.iter().for_each(|&v| int(out, v));
        out.push(b't');
    }
    fn empty_ordered_dict(out: &mut Vec<u8>) {
        out.extend(b"ccollections\nOrderedDict\n)R");
    }
    let mut p = vec![0x80, 2];
    if let Some(key) = key {
        p.push(b'}');
        text(&mut p, key);
    }
    empty_ordered_dict(&mut p);
    p.push(b'(');
    for (i, (name, shape, values)) in entries.iter().enumerate() {
        text(&mut p, name);
        p.extend(b"ctorch._utils\n_rebuild_tensor_v2\n(");
        p.push(b'(');
        text(&mut p, "storage");
        p.extend(b"ctorch\nFloatStorage\n");
        text(&mut p, &i.to_string());
        text(&mut p, "cpu");
        int(&mut p, values.len());
        p.extend(b"tQ");
        int(&mut p, 0);
        ints(&mut p, shape);
        // Row-major (contiguous) strides.
        let strides: Vec<usize> = (0..shape.len())
            .map(|d| shape[d + 1..].iter().product())
            .collect();
        ints(&mut p, &strides);
        p.push(0x89); // requires_grad = False
        empty_ordered_dict(&mut p); // backward hooks
        p.extend(b"tR");
    }
    p.push(b'u');
    if key.is_some() {
        p.push(b's');
    }
    p.push(b'.');
    p
}

/// A PyTorch 1.6+ zip checkpoint: `archive/data.pkl` plus one raw storage per tensor.
fn write_pth(path: &Path, entries: &[Entry], key: Option<&str>) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("archive/data.pkl", stored).unwrap();
    zip.write_all(&state_dict_pickle(entries, key)).unwrap();
    zip.start_file("archive/byteorder", stored).unwrap();
    zip.write_all(b"little").unwrap();
    for (i, (_, _, values)) in entries.iter().enumerate() {
        zip.start_file(format!("archive/data/{i}"), stored).unwrap();
        for v in values {
            zip.write_all(&v.to_le_bytes()).unwrap();
        }
    }
    zip.start_file("archive/version", stored).unwrap();
    zip.write_all(b"3\n").unwrap();
    zip.finish().unwrap();
}

fn cloud(device: &Device) -> Tensor<3> {
    let pts: Vec<f32> = (0..3 * 24)
        .map(|i| ((i * 37 % 23) as f32 / 11.0) - 1.0)
        .collect();
    Tensor::from_data(TensorData::new(pts, [1, 24, 3]), device)
}

fn eps_output(net: &EpsNet) -> Vec<f32> {
    let device = crate::inference_device();
    let object = net.encoder.forward(cloud(&device));
    let time = crate::layers::sinusoidal_rows(&[1.0, 4.0, 9.0], 8, &device);
    let x: Vec<f32> = (0..18).map(|i| (i as f32 * 0.37).sin()).collect();
    net.forward(
        object,
        time,
        Tensor::from_data(TensorData::new(x, [3, 6]), &device),
    )
    .into_data()
    .try_to_vec()
    .unwrap()
}

fn disc_output(net: &Discriminator) -> Vec<f32> {
    let device = crate::inference_device();
    let object = net.encoder.forward(cloud(&device));
    let poses: Vec<f32> = (0..24).map(|i| (i as f32 * 0.61).cos()).collect();
    net.forward(
        object,
        Tensor::from_data(TensorData::new(poses, [2, 12]), &device),
    )
    .into_data()
    .try_to_vec()
    .unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("steer2grasp-foreign-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A tiny ε-network (seed 7) and its parameters renamed the PyTorch way.
fn eps_and_pytorch_entries() -> (EpsNet, Vec<Entry>) {
    let device = crate::inference_device();
    let net = EpsNet::new(&tiny_graspgen(), 7, &device).unwrap();
    let entries = pytorch_entries(&net)
        .into_iter()
        .map(|(n, s, v)| (pytorch_name(&n), s, v))
        .collect();
    (net, entries)
}

#[test]
fn safetensors_in_pytorch_naming_and_layout_reproduce_the_model() {
    let (net, entries) = eps_and_pytorch_entries();
    // The file must really be in PyTorch layout: a [out, in] weight for the 6 → 8 embedding.
    let sample = entries
        .iter()
        .find(|e| e.0 == "module.sample_embed.0.weight")
        .unwrap();
    assert_eq!(sample.1, vec![8, 6]);
    let path = temp_dir("st").join("eps.safetensors");
    write_safetensors(&path, &entries);

    let loaded: EpsNet = load_foreign(&path, &tiny_graspgen(), &ForeignOptions::default()).unwrap();
    assert_eq!(eps_output(&loaded), eps_output(&net));
    // And a freshly initialised network differs, so the comparison above can fail.
    let other = EpsNet::new(&tiny_graspgen(), 8, &crate::inference_device()).unwrap();
    assert_ne!(eps_output(&other), eps_output(&net));
}

#[test]
fn pth_under_a_model_key_with_conv1d_encoder_and_user_remaps_reproduces_the_model() {
    let device = crate::inference_device();
    let net = Discriminator::new(&tiny_discriminator(), 3, &device).unwrap();
    // A typical PointNet port: `feat.conv1`, `feat.conv2` as Conv1d(kernel 1), a head `fc`.
    let entries: Vec<Entry> = pytorch_entries(&net)
        .into_iter()
        .map(|(name, mut shape, values)| {
            let renamed = if let Some(rest) = name.strip_prefix("encoder.layers.") {
                let (i, p) = rest.split_once('.').unwrap();
                if p == "weight" {
                    shape.push(1);
                }
                format!("feat.conv{}.{p}", i.parse::<usize>().unwrap() + 1)
            } else if let Some(rest) = name.strip_prefix("head.layers.") {
                format!("fc.{rest}")
            } else {
                name
            };
            (renamed, shape, values)
        })
        .collect();
    let path = temp_dir("pth").join("disc.pth");
    write_pth(&path, &entries, Some("model"));

    let options = ForeignOptions::default()
        .with_top_level_key("model")
        .with_remap(r"^feat\.conv(\d+)\.", "encoder.layers.$1.")
        .with_remap(r"^fc\.", "head.layers.");
    // conv1, conv2 become indices 1, 2; contiguous renumbering makes them 0, 1.
    let loaded: Discriminator = load_foreign(&path, &tiny_discriminator(), &options).unwrap();
    assert_eq!(disc_output(&loaded), disc_output(&net));
}

#[test]
fn a_missing_top_level_key_is_named_with_the_keys_there_are() {
    let (_, entries) = eps_and_pytorch_entries();
    let path = temp_dir("key").join("eps.pth");
    write_pth(&path, &entries, Some("state_dict"));
    let options = ForeignOptions::default().with_top_level_key("model");
    let err = load_foreign::<EpsNet>(&path, &tiny_graspgen(), &options)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("eps.pth") && err.contains("'model'") && err.contains("state_dict"),
        "{err}"
    );
}

#[test]
fn a_missing_tensor_names_the_parameter_and_the_file() {
    let (_, mut entries) = eps_and_pytorch_entries();
    entries.retain(|e| e.0 != "module.head.2.bias");
    let path = temp_dir("missing").join("eps.safetensors");
    write_safetensors(&path, &entries);
    let err = load_foreign::<EpsNet>(&path, &tiny_graspgen(), &ForeignOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("head.layers.1.bias") && err.contains("eps.safetensors"),
        "{err}"
    );

    let lenient = ForeignOptions {
        allow_missing: true,
        ..ForeignOptions::default()
    };
    load_foreign::<EpsNet>(&path, &tiny_graspgen(), &lenient).unwrap();
}

#[test]
fn another_architecture_is_refused_naming_the_parameter_and_both_shapes() {
    let device = crate::inference_device();
    let wider = GraspGenConfig {
        head: vec![32, 16],
        ..tiny_graspgen()
    };
    let net = EpsNet::new(&wider, 1, &device).unwrap();
    let entries: Vec<Entry> = pytorch_entries(&net)
        .into_iter()
        .map(|(n, s, v)| (pytorch_name(&n), s, v))
        .collect();
    let path = temp_dir("arch").join("wide.safetensors");
    write_safetensors(&path, &entries);
    let err = load_foreign::<EpsNet>(&path, &tiny_graspgen(), &ForeignOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("head.layers.0.weight") && err.contains("module.head.0.weight"),
        "{err}"
    );
    assert!(
        err.contains("[32, 32]") && err.contains("wide.safetensors"),
        "{err}"
    );
}

#[test]
fn an_unused_tensor_is_an_error_unless_allowed() {
    let (_, mut entries) = eps_and_pytorch_entries();
    entries.push(("module.ema_decay".into(), vec![1], vec![0.999]));
    let path = temp_dir("unused").join("eps.safetensors");
    write_safetensors(&path, &entries);
    let err = load_foreign::<EpsNet>(&path, &tiny_graspgen(), &ForeignOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("module.ema_decay") && err.contains("eps.safetensors"),
        "{err}"
    );
    let lenient = ForeignOptions {
        allow_unused: true,
        ..ForeignOptions::default()
    };
    load_foreign::<EpsNet>(&path, &tiny_graspgen(), &lenient).unwrap();
}

#[test]
fn a_bad_remap_pattern_and_a_bad_extension_are_named() {
    let (_, entries) = eps_and_pytorch_entries();
    let path = temp_dir("bad").join("eps.safetensors");
    write_safetensors(&path, &entries);
    let options = ForeignOptions::default().with_remap("enc(oder", "x");
    let err = load_foreign::<EpsNet>(&path, &tiny_graspgen(), &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("enc(oder"), "{err}");
    let err = load_foreign::<EpsNet>(
        path.with_extension("onnx"),
        &tiny_graspgen(),
        &ForeignOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("eps.onnx") && err.contains(".safetensors"),
        "{err}"
    );
}

#[test]
fn weights_option_detects_foreign_files_and_reads_loader_options_from_the_description() {
    let (net, entries) = eps_and_pytorch_entries();
    let dir = temp_dir("weights");
    let path = dir.join("eps.safetensors");
    // Under a prefix, so the description's "foreign" options must be honoured to load it.
    let prefixed: Vec<Entry> = entries
        .into_iter()
        .map(|(n, s, v)| (format!("model.{n}"), s, v))
        .collect();
    write_safetensors(&path, &prefixed);
    let meta = serde_json::json!({"kind": "grasp_gen", "config": tiny_graspgen(), "foreign": {"top_level_key": "model"}});
    std::fs::write(dir.join("eps.json"), meta.to_string()).unwrap();

    let weights = Weights::from_option(Some(path.as_path()));
    assert_eq!(
        weights,
        Weights::Foreign {
            path: path.clone(),
            meta: dir.join("eps.json")
        }
    );
    let (loaded, config) = weights.load::<EpsNet>().unwrap();
    assert_eq!(config, tiny_graspgen());
    assert_eq!(eps_output(&loaded), eps_output(&net));
    // The other prior's kind in the description is refused before the weights are read.
    assert!(
        Weights::from_option(Some(path.as_path()))
            .load::<Discriminator>()
            .is_err()
    );
    assert_eq!(
        Weights::from_option(Some(Path::new("run/eps"))),
        Weights::File("run/eps".into())
    );
}
