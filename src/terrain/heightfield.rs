//! A heightfield: a grid of ground heights read from a file (CSV or a greyscale PNG) or
//! generated (random rough ground with a seed, as terrain generators for learning do).
//!
//! The grid's row 0 is its top edge (largest `y`, as in an image), its column 0 its left edge
//! (smallest `x`); its samples are `cell` apart around `center`. Between samples the ground is
//! the two triangles per cell that parry3d's `HeightField` makes of it (the Rapier plant's
//! collider), so that every plant and check reads the same surface.
//!
//! Every size is bounded before anything is allocated: a file of at most [`MAX_FILE_BYTES`],
//! at most [`MAX_SIDE`] samples a side and [`MAX_SAMPLES`] in all.

use nalgebra::Vector2;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest heightfield file read, bytes (64 MiB).
pub const MAX_FILE_BYTES: u64 = 64 << 20;
/// The most samples along one side.
pub const MAX_SIDE: usize = 4096;
/// The most samples in all (2048²: 32 MiB of heights).
pub const MAX_SAMPLES: usize = 2048 * 2048;

/// Random rough ground (`generate = { … }`): uniform heights in `[0, amplitude]` drawn every
/// `feature` samples from a seeded ChaCha8 stream and interpolated bilinearly between, faded to
/// the plane within `clear_radius` of the ground's origin (where the robot starts).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RoughGround {
    /// Samples along y.
    pub rows: usize,
    /// Samples along x.
    pub cols: usize,
    /// The highest bump, m.
    pub amplitude: f64,
    /// The seed.
    pub seed: u64,
    /// Samples between two random draws (default 4).
    #[serde(default = "default_feature")]
    pub feature: usize,
    /// The radius about the origin kept flat, m (default 0.5).
    #[serde(default = "default_clear_radius")]
    pub clear_radius: f64,
}

fn default_feature() -> usize {
    4
}

fn default_clear_radius() -> f64 {
    0.5
}

/// A scenario's `[terrain.heightfield]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeightfieldConfig {
    /// A grid file, relative to the scenario: `.csv` (one row of heights per line, `#`
    /// comments) or `.png` (8- or 16-bit greyscale).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// Generated rough ground instead of a file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generate: Option<RoughGround>,
    /// The spacing of the samples, m.
    pub cell: f64,
    /// Metres per unit of the file's values (a PNG's grey levels; default 1).
    #[serde(default = "one")]
    pub scale: f64,
    /// Where the grid's centre lies on the ground, `[x, y]` m (default the origin).
    #[serde(default)]
    pub center: [f64; 2],
}

fn one() -> f64 {
    1.0
}

/// A loaded heightfield.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Samples along y (rows) and x (columns).
    pub rows: usize,
    /// Samples along x.
    pub cols: usize,
    /// The spacing, m.
    pub cell: f64,
    /// The grid's centre, m.
    pub center: Vector2<f64>,
    /// Heights row by row from the top, m.
    pub heights: Vec<f64>,
}

impl Grid {
    /// The height at row `i`, column `j`.
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.heights[i * self.cols + j]
    }

    /// The grid as a heightfield CSV that `[terrain.heightfield] file` reads back bit for bit
    /// (with the grid's `cell` and `center`, `scale` 1): a header of `#` comments, then one row
    /// of heights a line, from the top (+y) down, each in the shortest form that round-trips.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let mut out = format!(
            "# mobman: a heightfield of {} rows by {} columns, heights in m above the plane, rows \
             from +y down to -y\n# read back by [terrain.heightfield] file = \"heightfield.csv\", \
             cell = {}, center = [{}, {}]\n",
            self.rows, self.cols, self.cell, self.center.x, self.center.y
        );
        for row in self.heights.chunks(self.cols) {
            for (j, h) in row.iter().enumerate() {
                let separator = if j == 0 { "" } else { "," };
                // Writing into a String cannot fail.
                let _ = write!(out, "{separator}{h}");
            }
            out.push('\n');
        }
        out
    }

    /// The grid's extent `(width along x, depth along y)`, m.
    pub fn extent(&self) -> (f64, f64) {
        (
            self.cell * (self.cols - 1) as f64,
            self.cell * (self.rows - 1) as f64,
        )
    }

    /// The ground's height at `p` on the grid's triangles (none off the grid).
    pub fn height_at(&self, p: Vector2<f64>) -> Option<f64> {
        let (width, depth) = self.extent();
        // Column coordinate from the left edge, row coordinate from the top edge.
        let u = (p.x - (self.center.x - 0.5 * width)) / self.cell;
        let w = ((self.center.y + 0.5 * depth) - p.y) / self.cell;
        let (last_j, last_i) = ((self.cols - 1) as f64, (self.rows - 1) as f64);
        if !(0.0..=last_j).contains(&u) || !(0.0..=last_i).contains(&w) {
            return None;
        }
        let j = (u.floor() as usize).min(self.cols - 2);
        let i = (w.floor() as usize).min(self.rows - 2);
        let (u, w) = (u - j as f64, w - i as f64);
        let (h00, h10, h01, h11) = (
            self.at(i, j),
            self.at(i + 1, j),
            self.at(i, j + 1),
            self.at(i + 1, j + 1),
        );
        // parry3d's two triangles per cell: (p00, p10, p01) and (p10, p11, p01).
        Some(if u + w <= 1.0 {
            h00 + w * (h10 - h00) + u * (h01 - h00)
        } else {
            h11 + (1.0 - w) * (h01 - h11) + (1.0 - u) * (h10 - h11)
        })
    }

    /// The highest sample, m.
    pub fn max_height(&self) -> f64 {
        self.heights
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The grid sides checked against the bounds.
fn check_sides(rows: usize, cols: usize, what: &str) -> Result<(), String> {
    if rows < 2 || cols < 2 || rows > MAX_SIDE || cols > MAX_SIDE || rows * cols > MAX_SAMPLES {
        return Err(format!(
            "{what}: {rows} × {cols} samples: a heightfield needs 2 to {MAX_SIDE} a side and at \
             most {MAX_SAMPLES} in all"
        ));
    }
    Ok(())
}

impl HeightfieldConfig {
    /// The table checked (exactly one source, a positive cell, a finite scale and centre).
    pub fn check(&self) -> Result<(), String> {
        if self.file.is_some() == self.generate.is_some() {
            return Err(
                "[terrain.heightfield]: give exactly one of file = \"….csv\" | \"….png\" \
                        or generate = { rows, cols, amplitude, seed }"
                    .into(),
            );
        }
        if !(self.cell.is_finite() && self.cell > 0.0 && self.cell <= 100.0) {
            return Err(format!(
                "[terrain.heightfield] cell = {}: give the spacing of the samples in (0, 100] m",
                self.cell
            ));
        }
        if !(self.scale.is_finite() && self.scale.abs() <= 1e3) {
            return Err(format!(
                "[terrain.heightfield] scale = {}: give metres per unit, |scale| ≤ 1000",
                self.scale
            ));
        }
        if !self.center.iter().all(|c| c.is_finite()) {
            return Err(format!(
                "[terrain.heightfield] center = {:?}: give a finite [x, y]",
                self.center
            ));
        }
        if let Some(g) = &self.generate {
            check_sides(g.rows, g.cols, "[terrain.heightfield] generate")?;
            if !(g.amplitude.is_finite() && (0.0..=10.0).contains(&g.amplitude)) {
                return Err(format!(
                    "[terrain.heightfield] generate amplitude = {}: give the highest bump in [0, 10] m",
                    g.amplitude
                ));
            }
            if g.feature == 0 || !(g.clear_radius.is_finite() && g.clear_radius >= 0.0) {
                return Err(format!(
                    "[terrain.heightfield] generate feature = {}, clear_radius = {}: give a \
                     feature ≥ 1 sample and a clear radius ≥ 0 m",
                    g.feature, g.clear_radius
                ));
            }
        }
        Ok(())
    }

    /// The grid, read (files relative to `dir`) or generated.
    pub fn load(&self, dir: &Path) -> Result<Grid, String> {
        self.check()?;
        let center = Vector2::new(self.center[0], self.center[1]);
        let (rows, cols, mut heights) = match (&self.file, &self.generate) {
            (Some(file), _) => {
                let path = dir.join(file);
                let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
                match ext.to_ascii_lowercase().as_str() {
                    "csv" | "txt" => read_csv(&path)?,
                    "png" => read_png(&path)?,
                    _ => {
                        return Err(format!(
                            "{}: a heightfield is a .csv or a .png file",
                            path.display()
                        ))
                    }
                }
            }
            (None, Some(g)) => (g.rows, g.cols, generate(g, self.cell, center)),
            (None, None) => unreachable!("checked: exactly one source"),
        };
        for h in &mut heights {
            *h *= self.scale;
        }
        Ok(Grid {
            rows,
            cols,
            cell: self.cell,
            center,
            heights,
        })
    }
}

/// Opens `path` for reading at most [`MAX_FILE_BYTES`] (refusing a larger file before reading).
fn open_bounded(path: &Path) -> Result<std::io::Take<std::fs::File>, String> {
    let file = std::fs::File::open(path)
        .map_err(|e| format!("{}: cannot read the heightfield: {e}", path.display()))?;
    let size = file
        .metadata()
        .map_err(|e| format!("{}: cannot read the heightfield: {e}", path.display()))?
        .len();
    if size > MAX_FILE_BYTES {
        return Err(format!(
            "{}: the heightfield file is {size} bytes, more than the {MAX_FILE_BYTES} read",
            path.display()
        ));
    }
    Ok(file.take(MAX_FILE_BYTES))
}

/// A CSV grid: one row of heights per line, comma separated; blank lines and `#` comments skipped.
fn read_csv(path: &Path) -> Result<(usize, usize, Vec<f64>), String> {
    let mut text = String::new();
    open_bounded(path)?.read_to_string(&mut text).map_err(|e| {
        format!(
            "{}: cannot read the heightfield as text: {e}",
            path.display()
        )
    })?;
    let mut heights = Vec::new();
    let (mut rows, mut cols) = (0usize, None::<usize>);
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let at = |column: usize| format!("{}:{}: column {column}", path.display(), n + 1);
        let mut count = 0;
        for (c, field) in line.split(',').enumerate() {
            let field = field.trim();
            let h: f64 = field.parse().map_err(|_| {
                format!(
                    "{}: '{field}' is not a number; give heights in metres (or scale units)",
                    at(c + 1)
                )
            })?;
            if !h.is_finite() {
                return Err(format!("{}: height {field} is not finite", at(c + 1)));
            }
            count += 1;
            if count > MAX_SIDE || heights.len() >= MAX_SAMPLES {
                return Err(format!(
                    "{}: more than {MAX_SIDE} samples a row or {MAX_SAMPLES} in all",
                    at(c + 1)
                ));
            }
            heights.push(h);
        }
        match cols {
            None => cols = Some(count),
            Some(c) if c != count => {
                return Err(format!(
                    "{}:{}: {count} heights where the rows above have {c}; every row needs as many",
                    path.display(),
                    n + 1
                ))
            }
            Some(_) => {}
        }
        rows += 1;
    }
    let cols = cols.unwrap_or(0);
    check_sides(rows, cols, &path.display().to_string())?;
    Ok((rows, cols, heights))
}

/// A greyscale PNG grid (8 or 16 bits): its levels, row 0 at the top.
fn read_png(path: &Path) -> Result<(usize, usize, Vec<f64>), String> {
    let name = path.display();
    let mut decoder = png::Decoder::new(open_bounded(path)?);
    decoder.set_limits(png::Limits {
        bytes: (MAX_SAMPLES * 2) + (1 << 20),
    });
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder
        .read_info()
        .map_err(|e| format!("{name}: not a PNG this reads: {e}"))?;
    let info = reader.info();
    let (cols, rows) = (info.width as usize, info.height as usize);
    check_sides(rows, cols, &name.to_string())?;
    let (color, depth) = (info.color_type, info.bit_depth);
    if color != png::ColorType::Grayscale
        || !matches!(depth, png::BitDepth::Eight | png::BitDepth::Sixteen)
    {
        return Err(format!(
            "{name}: a {color:?} PNG of {depth:?} bits: give an 8- or 16-bit greyscale image"
        ));
    }
    let mut buffer = vec![0u8; reader.output_buffer_size()];
    let frame = reader
        .next_frame(&mut buffer)
        .map_err(|e| format!("{name}: the PNG's image data is damaged: {e}"))?;
    let data = &buffer[..frame.buffer_size()];
    let wide = depth == png::BitDepth::Sixteen;
    let stride = frame.line_size;
    let mut heights = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        let line = &data[i * stride..(i + 1) * stride];
        for j in 0..cols {
            heights.push(if wide {
                f64::from(u16::from_be_bytes([line[2 * j], line[2 * j + 1]]))
            } else {
                f64::from(line[j])
            });
        }
    }
    Ok((rows, cols, heights))
}

/// Random rough ground (see [`RoughGround`]), heights in m before the scale.
fn generate(g: &RoughGround, cell: f64, center: Vector2<f64>) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(g.seed);
    let (coarse_rows, coarse_cols) = ((g.rows - 1) / g.feature + 2, (g.cols - 1) / g.feature + 2);
    let coarse: Vec<f64> = (0..coarse_rows * coarse_cols)
        .map(|_| g.amplitude * rng.random::<f64>())
        .collect();
    let (width, depth) = (cell * (g.cols - 1) as f64, cell * (g.rows - 1) as f64);
    let mut heights = Vec::with_capacity(g.rows * g.cols);
    for i in 0..g.rows {
        for j in 0..g.cols {
            let (a, b) = (i as f64 / g.feature as f64, j as f64 / g.feature as f64);
            let (i0, j0) = (a.floor() as usize, b.floor() as usize);
            let (fa, fb) = (a - i0 as f64, b - j0 as f64);
            let at = |r: usize, c: usize| coarse[r * coarse_cols + c];
            let h = (1.0 - fa) * ((1.0 - fb) * at(i0, j0) + fb * at(i0, j0 + 1))
                + fa * ((1.0 - fb) * at(i0 + 1, j0) + fb * at(i0 + 1, j0 + 1));
            // Faded to the plane near the origin: the robot starts on flat ground.
            let p = Vector2::new(
                center.x - 0.5 * width + j as f64 * cell,
                center.y + 0.5 * depth - i as f64 * cell,
            );
            let fade = if g.clear_radius > 0.0 {
                ((p.norm() - g.clear_radius) / g.clear_radius).clamp(0.0, 1.0)
            } else {
                1.0
            };
            heights.push(fade * h);
        }
    }
    heights
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str, text: &[u8]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("mobman-hf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    fn config(file: &Path) -> HeightfieldConfig {
        HeightfieldConfig {
            file: Some(file.to_path_buf()),
            generate: None,
            cell: 0.5,
            scale: 1.0,
            center: [0.0, 0.0],
        }
    }

    #[test]
    fn a_csv_grid_reads_row_zero_at_the_top_and_interpolates_on_parrys_triangles() {
        let path = scratch("g.csv", b"# heights\n0, 0, 1\n0, 0, 0\n\n0, 0, 0\n");
        let grid = config(&path).load(Path::new("/")).unwrap();
        assert_eq!((grid.rows, grid.cols), (3, 3));
        // The 1 is at the top-right corner: x = +0.5, y = +0.5.
        let h = |x, y| grid.height_at(Vector2::new(x, y)).unwrap();
        assert_eq!(h(0.5, 0.5), 1.0);
        assert!((h(0.5, 0.25) - 0.5).abs() < 1e-12);
        assert!(h(0.0, 0.0).abs() < 1e-12);
        assert_eq!(grid.height_at(Vector2::new(0.6, 0.0)), None);
    }

    #[test]
    fn malformed_and_oversized_grids_are_refused_with_their_line() {
        let bad = scratch("bad.csv", b"0, 0\n0, x\n");
        let e = config(&bad).load(Path::new("/")).unwrap_err();
        assert!(
            e.contains("bad.csv:2: column 2") && e.contains("'x'"),
            "{e}"
        );
        let ragged = scratch("ragged.csv", b"0, 0\n0, 0, 0\n");
        assert!(config(&ragged)
            .load(Path::new("/"))
            .unwrap_err()
            .contains(":2:"));
        let nan = scratch("nan.csv", b"0, 0\n0, NaN\n");
        assert!(config(&nan)
            .load(Path::new("/"))
            .unwrap_err()
            .contains("not finite"));
        let wide = format!("{}\n", vec!["0"; MAX_SIDE + 1].join(","));
        let wide = scratch("wide.csv", wide.as_bytes());
        assert!(config(&wide)
            .load(Path::new("/"))
            .unwrap_err()
            .contains("more than"));
        let png = scratch("fake.png", b"not a png at all");
        assert!(config(&png)
            .load(Path::new("/"))
            .unwrap_err()
            .contains("not a PNG"));
    }

    #[test]
    fn a_sixteen_bit_png_reads_its_levels_and_rough_ground_is_seeded() {
        let path = std::env::temp_dir().join(format!("mobman-hf-{}-g.png", std::process::id()));
        {
            let file = std::fs::File::create(&path).unwrap();
            let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), 2, 2);
            encoder.set_color(png::ColorType::Grayscale);
            encoder.set_depth(png::BitDepth::Sixteen);
            let mut writer = encoder.write_header().unwrap();
            writer
                .write_image_data(&[0, 0, 0xff, 0xff, 0, 1, 0, 2])
                .unwrap();
        }
        let mut c = config(&path);
        c.scale = 1e-3;
        let grid = c.load(Path::new("/")).unwrap();
        assert_eq!(grid.heights, vec![0.0, 65.535, 0.001, 0.002]);
        let rough = HeightfieldConfig {
            file: None,
            generate: Some(RoughGround {
                rows: 64,
                cols: 64,
                amplitude: 0.02,
                seed: 7,
                feature: 4,
                clear_radius: 0.5,
            }),
            cell: 0.1,
            scale: 1.0,
            center: [0.0, 0.0],
        };
        let (a, b) = (
            rough.load(Path::new(".")).unwrap(),
            rough.load(Path::new(".")).unwrap(),
        );
        assert_eq!(a, b, "the same seed, the same ground");
        assert!(a.max_height() <= 0.02 && a.max_height() > 0.01);
        assert_eq!(
            a.height_at(Vector2::new(0.0, 0.0)),
            Some(0.0),
            "flat at the start"
        );
    }

    #[test]
    fn a_grid_written_as_csv_reads_back_bit_for_bit() {
        let rough = HeightfieldConfig {
            file: None,
            generate: Some(RoughGround {
                rows: 33,
                cols: 47,
                amplitude: 0.03,
                seed: 11,
                feature: 3,
                clear_radius: 0.2,
            }),
            cell: 0.07,
            scale: 1.0,
            center: [1.5, -0.25],
        };
        let grid = rough.load(Path::new(".")).unwrap();
        let path = scratch("written.csv", grid.to_csv().as_bytes());
        let mut again = config(&path);
        (again.cell, again.center) = (grid.cell, [grid.center.x, grid.center.y]);
        let read = again.load(Path::new("/")).unwrap();
        assert_eq!((read.rows, read.cols), (33, 47));
        assert!(
            (read.heights.iter().zip(&grid.heights)).all(|(a, b)| a.to_bits() == b.to_bits()),
            "bit for bit"
        );
        assert_eq!(read, grid);
    }
}
