//! ParaView output: one VTK XML PolyData file (`.vtp`) per frame, one vertex per particle with
//! every particle field as point data (inline base64 binary arrays, UInt64 headers), and a
//! `.pvd` collection listing the frames with their times (VTK file formats, Kitware, "VTK XML
//! formats").

use super::atomic::write_atomic;
use super::base64::{decode, encode_into};
use crate::scene::particles::NO_BODY;
use crate::scene::{ParticleKind, Particles};
use crate::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

/// The point-data arrays written for every particle (`body`: the rigid-body index of a body
/// particle, −1 for every other particle; `material`: a fluid particle's fluid material, its
/// index in the case's fluid materials — water or the failed soil after a phase change). A free-surface run also writes the Int32 array
/// [`SURFACE_ARRAY`] (1 on the free-surface particles of the step, else 0).
pub const POINT_ARRAYS: [&str; 8] = [
    "velocity", "pressure", "density", "mass", "kind", "id", "body", "material",
];

/// The `body` value of a particle: its body index, −1 for [`NO_BODY`].
pub fn body_value(body: u32) -> i32 {
    if body == NO_BODY {
        -1
    } else {
        i32::try_from(body).unwrap_or(i32::MAX)
    }
}

/// Appends one `DataArray` element: base64 of an 8-byte little-endian byte count followed by
/// the little-endian values.
pub(crate) fn data_array(out: &mut String, vtk_type: &str, name: &str, comps: usize, bytes: &[u8]) {
    let _ = write!(
        out,
        "        <DataArray type=\"{vtk_type}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"binary\">"
    );
    let mut payload = Vec::with_capacity(8 + bytes.len());
    payload.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
    payload.extend_from_slice(bytes);
    encode_into(&payload, out);
    out.push_str("</DataArray>\n");
}

pub(crate) fn f64_bytes(v: impl Iterator<Item = f64>) -> Vec<u8> {
    v.flat_map(f64::to_le_bytes).collect()
}

/// Three components per point (2D vectors get z = 0, as VTK wants 3).
pub(crate) fn vec3_bytes<const D: usize>(v: &[nalgebra::SVector<f64, D>]) -> Vec<u8> {
    f64_bytes(
        v.iter()
            .flat_map(|x| (0..3).map(move |k| if k < D { x[k] } else { 0.0 })),
    )
}

/// The name of the free-surface flag array of a free-surface run.
pub const SURFACE_ARRAY: &str = "free_surface";

/// The name of the Float64 array of each particle's apparent dynamic viscosity (Pa·s) that
/// `ryushi run` writes in every fluid frame.
pub const VISCOSITY_ARRAY: &str = "viscosity";

/// The optional per-particle fields of a frame besides those of [`POINT_ARRAYS`].
#[derive(Debug, Clone, Copy, Default)]
pub struct ExtraFields<'a> {
    /// Free-surface flags, written as [`SURFACE_ARRAY`].
    pub surface: Option<&'a [bool]>,
    /// Apparent dynamic viscosity μ_app (Pa·s), written as [`VISCOSITY_ARRAY`].
    pub viscosity: Option<&'a [f64]>,
}

/// The `.vtp` text of `particles` at `time` (also stored as the field `TimeValue`) and `step`,
/// with the free-surface flags `surface` (one per particle) when given.
pub fn vtp_string<const D: usize>(
    particles: &Particles<D>,
    time: f64,
    step: usize,
    surface: Option<&[bool]>,
) -> String {
    vtp_string_with(
        particles,
        time,
        step,
        ExtraFields {
            surface,
            viscosity: None,
        },
    )
}

/// [`vtp_string`] with the optional fields `extra` (each one value per particle).
pub fn vtp_string_with<const D: usize>(
    particles: &Particles<D>,
    time: f64,
    step: usize,
    extra: ExtraFields,
) -> String {
    let surface = extra.surface;
    let n = particles.len();
    let mut s = String::with_capacity(120 * n + 2000);
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    s.push_str("  <PolyData>\n    <FieldData>\n");
    let _ = writeln!(
        s,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time:e}</DataArray>"
    );
    let _ = writeln!(
        s,
        "      <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">{step}</DataArray>"
    );
    s.push_str("    </FieldData>\n");
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    s.push_str("      <PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    data_array(
        &mut s,
        "Float64",
        "velocity",
        3,
        &vec3_bytes(&particles.velocity),
    );
    data_array(
        &mut s,
        "Float64",
        "pressure",
        1,
        &f64_bytes(particles.pressure.iter().copied()),
    );
    data_array(
        &mut s,
        "Float64",
        "density",
        1,
        &f64_bytes(particles.density.iter().copied()),
    );
    data_array(
        &mut s,
        "Float64",
        "mass",
        1,
        &f64_bytes(particles.mass.iter().copied()),
    );
    let kind: Vec<u8> = particles
        .kind
        .iter()
        .flat_map(|k| (*k as i32).to_le_bytes())
        .collect();
    data_array(&mut s, "Int32", "kind", 1, &kind);
    let id: Vec<u8> = particles
        .id
        .iter()
        .flat_map(|&i| (i as i64).to_le_bytes())
        .collect();
    data_array(&mut s, "Int64", "id", 1, &id);
    let body: Vec<u8> = particles
        .body
        .iter()
        .flat_map(|&b| body_value(b).to_le_bytes())
        .collect();
    data_array(&mut s, "Int32", "body", 1, &body);
    let material: Vec<u8> = particles
        .material
        .iter()
        .flat_map(|&m| i32::from(m).to_le_bytes())
        .collect();
    data_array(&mut s, "Int32", "material", 1, &material);
    if let Some(flags) = surface {
        let f: Vec<u8> = flags
            .iter()
            .flat_map(|&b| i32::from(b).to_le_bytes())
            .collect();
        data_array(&mut s, "Int32", SURFACE_ARRAY, 1, &f);
    }
    if let Some(mu) = extra.viscosity {
        data_array(
            &mut s,
            "Float64",
            VISCOSITY_ARRAY,
            1,
            &f64_bytes(mu.iter().copied()),
        );
    }
    s.push_str("      </PointData>\n      <Points>\n");
    data_array(
        &mut s,
        "Float64",
        "Points",
        3,
        &vec3_bytes(&particles.position),
    );
    s.push_str("      </Points>\n      <Verts>\n");
    let conn: Vec<u8> = (0..n as i64).flat_map(i64::to_le_bytes).collect();
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    let offsets: Vec<u8> = (1..=n as i64).flat_map(i64::to_le_bytes).collect();
    data_array(&mut s, "Int64", "offsets", 1, &offsets);
    s.push_str("      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    s
}

/// Writes `particles` (and the free-surface flags, when given) as a `.vtp` file (atomically).
pub fn write_vtp<const D: usize>(
    path: &Path,
    particles: &Particles<D>,
    time: f64,
    step: usize,
    surface: Option<&[bool]>,
) -> Result<()> {
    write_atomic(path, vtp_string(particles, time, step, surface).as_bytes())
}

/// Writes `particles` with the optional fields `extra` as a `.vtp` file (atomically).
pub fn write_vtp_with<const D: usize>(
    path: &Path,
    particles: &Particles<D>,
    time: f64,
    step: usize,
    extra: ExtraFields,
) -> Result<()> {
    write_atomic(
        path,
        vtp_string_with(particles, time, step, extra).as_bytes(),
    )
}

/// Writes the `.pvd` collection of `frames` (time, file name relative to the `.pvd`).
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, f) in frames {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(path, s.as_bytes())
}

/// The file name of frame `k`: `particles_NNNNN.vtp`.
pub fn frame_name(k: usize) -> String {
    format!("particles_{k:05}.vtp")
}

/// A frame read back from a `.vtp` this module wrote (for `ryushi render`).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Simulated time.
    pub time: f64,
    /// Positions, three components per point.
    pub points: Vec<[f64; 3]>,
    /// Velocity, three components per point.
    pub velocity: Vec<[f64; 3]>,
    /// Pressure per point.
    pub pressure: Vec<f64>,
    /// Density per point.
    pub density: Vec<f64>,
    /// [`ParticleKind`] code per point.
    pub kind: Vec<i32>,
    /// Rigid-body index per point, −1 for none (all −1 for a file without a `body` array).
    pub body: Vec<i32>,
    /// Fluid material index per point (all 0 for a file without a `material` array).
    pub material: Vec<i32>,
    /// Apparent dynamic viscosity per point (Pa·s), when the file has a [`VISCOSITY_ARRAY`].
    pub viscosity: Option<Vec<f64>>,
}

impl Frame {
    /// Whether point `i` is a fluid particle.
    pub fn is_fluid(&self, i: usize) -> bool {
        self.kind[i] == ParticleKind::Fluid as i32
    }
}

fn bad(path: &Path, what: &str) -> Error {
    Error::invalid(
        format!("{}: {what}", path.display()),
        "a .vtp file written by ryushi",
    )
}

/// The decoded bytes of the `DataArray` named `name` (after its 8-byte header).
fn array_bytes(path: &Path, text: &str, name: &str) -> Result<Vec<u8>> {
    let tag = format!("Name=\"{name}\"");
    let at = text
        .find(&tag)
        .ok_or_else(|| bad(path, &format!("no array `{name}`")))?;
    let start = at
        + text[at..]
            .find('>')
            .ok_or_else(|| bad(path, "unclosed tag"))?
        + 1;
    let end = start
        + text[start..]
            .find("</DataArray>")
            .ok_or_else(|| bad(path, "unclosed array"))?;
    let bytes = decode(&text[start..end]).ok_or_else(|| bad(path, "bad base64"))?;
    if bytes.len() < 8 {
        return Err(bad(path, "short array"));
    }
    Ok(bytes[8..].to_vec())
}

/// Reads a `.vtp` written by [`write_vtp`].
pub fn read_vtp(path: &Path) -> Result<Frame> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let f64s = |name: &str| -> Result<Vec<f64>> {
        Ok(array_bytes(path, &text, name)?
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    };
    let vec3 =
        |v: Vec<f64>| -> Vec<[f64; 3]> { v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect() };
    let time = text
        .split("Name=\"TimeValue\"")
        .nth(1)
        .and_then(|r| r.split('>').nth(1))
        .and_then(|r| r.split('<').next())
        .and_then(|t| t.trim().parse().ok())
        .ok_or_else(|| bad(path, "no TimeValue"))?;
    let kind: Vec<i32> = array_bytes(path, &text, "kind")?
        .chunks_exact(4)
        .map(|c| i32::from_le_bytes(c.try_into().expect("4 bytes")))
        .collect();
    let body = if text.contains("Name=\"body\"") {
        array_bytes(path, &text, "body")?
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect()
    } else {
        vec![-1; kind.len()]
    };
    let material = if text.contains("Name=\"material\"") {
        array_bytes(path, &text, "material")?
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect()
    } else {
        vec![0; kind.len()]
    };
    let frame = Frame {
        time,
        points: vec3(f64s("Points")?),
        velocity: vec3(f64s("velocity")?),
        pressure: f64s("pressure")?,
        density: f64s("density")?,
        kind,
        body,
        material,
        viscosity: if text.contains(&format!("Name=\"{VISCOSITY_ARRAY}\"")) {
            Some(f64s(VISCOSITY_ARRAY)?)
        } else {
            None
        },
    };
    let n = frame.points.len();
    if [
        frame.velocity.len(),
        frame.pressure.len(),
        frame.density.len(),
        frame.kind.len(),
        frame.body.len(),
        frame.material.len(),
        frame.viscosity.as_ref().map_or(n, Vec::len),
    ]
    .iter()
    .any(|&m| m != n)
    {
        return Err(bad(path, "arrays of different lengths"));
    }
    Ok(frame)
}

/// The frames (time, file) listed in a `.pvd` file.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, String)>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let attr = |tag: &str, name: &str| -> Option<String> {
        let key = format!("{name}=\"");
        let start = tag.find(&key)? + key.len();
        Some(tag[start..start + tag[start..].find('"')?].to_string())
    };
    let mut frames = Vec::new();
    for tag in text.split("<DataSet").skip(1) {
        let t = attr(tag, "timestep").and_then(|t| t.parse().ok());
        match (t, attr(tag, "file")) {
            (Some(t), Some(f)) => frames.push((t, f)),
            _ => return Err(bad(path, "a DataSet without timestep or file")),
        }
    }
    Ok(frames)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    #[test]
    fn a_written_frame_reads_back_bit_for_bit() {
        let mut p = Particles::<2>::new();
        for i in 0..5 {
            let k = p.push(
                SVector::from([i as f64 * 0.1, 0.3]),
                if i < 3 {
                    ParticleKind::Fluid
                } else {
                    ParticleKind::Wall
                },
                0.01,
                1000.0,
            );
            p.velocity[k] = SVector::from([1.0 / 3.0, -(i as f64)]);
            p.pressure[k] = std::f64::consts::PI * i as f64;
        }
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("f.vtp");
        write_vtp(&path, &p, 0.125, 7, None).expect("written");
        let f = read_vtp(&path).expect("read back");
        assert_eq!(f.time, 0.125);
        assert_eq!(f.points.len(), 5);
        for i in 0..5 {
            assert_eq!(f.points[i][0].to_bits(), p.position[i][0].to_bits());
            assert_eq!(f.points[i][2], 0.0);
            assert_eq!(f.velocity[i][0].to_bits(), p.velocity[i][0].to_bits());
            assert_eq!(f.pressure[i].to_bits(), p.pressure[i].to_bits());
            assert_eq!(f.is_fluid(i), i < 3);
            assert_eq!(f.body[i], -1);
        }
        assert_eq!(f.viscosity, None);
        // With the viscosity array.
        let mu: Vec<f64> = (0..5).map(|i| 0.1 + i as f64 / 3.0).collect();
        let extra = ExtraFields {
            surface: None,
            viscosity: Some(&mu),
        };
        write_vtp_with(&path, &p, 0.125, 7, extra).expect("written");
        let f = read_vtp(&path).expect("read back");
        assert_eq!(f.viscosity.as_deref(), Some(&mu[..]));
        let pvd = dir.path().join("c.pvd");
        write_pvd(&pvd, &[(0.0, frame_name(0)), (0.5, frame_name(1))]).expect("pvd");
        assert_eq!(
            read_pvd(&pvd).expect("pvd back"),
            vec![(0.0, frame_name(0)), (0.5, frame_name(1))]
        );
    }
}
