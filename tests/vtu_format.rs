//! The binary VTU encodings (issue 15, "output that does not swamp the run"): a reader of our
//! own for `format="appended"` raw data, plain and zlib-compressed (VTK's block header with
//! UInt64 sizes), written independently of the writer from the VTK file-format description;
//! every value comes back bit-identical, and the same grid gives the same bytes.

use std::collections::BTreeMap;
use std::io::Read;

use ldpm::io::vtu::{
    facets_grid, facets_grid_shared, facets_grid_shared_bare, CellType, FacetField, Values,
    VtuEncoding, VtuWriter, VTU_BLOCK_SIZE,
};
use ldpm::math::Vec3;

/// One `<DataArray>` of a file: its section, attributes and decoded little-endian payload.
#[derive(Debug)]
struct Array {
    section: String,
    ty: String,
    components: usize,
    bytes: Vec<u8>,
}

/// The value of attribute `key` in the tag text `tag`.
fn attr(tag: &str, key: &str) -> Option<String> {
    let pat = format!(" {key}=\"");
    let i = tag.find(&pat)? + pat.len();
    let j = i + tag[i..].find('"')?;
    Some(tag[i..j].to_string())
}

fn u64_at(b: &[u8], k: usize) -> u64 {
    u64::from_le_bytes(b[8 * k..8 * k + 8].try_into().unwrap())
}

/// Reads a `.vtu` in appended raw encoding: (NumberOfPoints, NumberOfCells, arrays by name).
fn read_appended(file: &[u8]) -> (usize, usize, BTreeMap<String, Array>) {
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = file
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("no raw AppendedData");
    let head = std::str::from_utf8(&file[..at]).expect("the XML part is text");
    let underscore = at
        + marker.len()
        + file[at + marker.len()..]
            .iter()
            .position(|&c| c == b'_')
            .unwrap();
    // Only white space between the tag and the `_`.
    assert!(file[at + marker.len()..underscore]
        .iter()
        .all(|c| c.is_ascii_whitespace()));
    let data = &file[underscore + 1..];
    let tail = b"\n  </AppendedData>\n</VTKFile>\n";
    assert!(data.ends_with(tail), "the file ends with the closing tags");
    let data = &data[..data.len() - tail.len()];
    let root = &head[head.find("<VTKFile").unwrap()..];
    let root = &root[..root.find('>').unwrap()];
    assert_eq!(attr(root, "header_type").as_deref(), Some("UInt64"));
    assert_eq!(attr(root, "byte_order").as_deref(), Some("LittleEndian"));
    let compressed = match attr(root, "compressor") {
        Some(c) => {
            assert_eq!(c, "vtkZLibDataCompressor");
            true
        }
        None => false,
    };
    let piece = &head[head.find("<Piece").unwrap()..];
    let n_points: usize = attr(piece, "NumberOfPoints").unwrap().parse().unwrap();
    let n_cells: usize = attr(piece, "NumberOfCells").unwrap().parse().unwrap();
    let mut arrays = BTreeMap::new();
    let mut section = String::new();
    let mut end_of_last = 0usize;
    for tag in head.split('<').skip(1) {
        let tag = &tag[..tag.find('>').unwrap()];
        let name = tag.split_whitespace().next().unwrap();
        if ["Points", "Cells", "PointData", "CellData"].contains(&name) {
            section = name.to_string();
        }
        if name != "DataArray" {
            continue;
        }
        assert!(tag.ends_with('/'), "appended arrays are empty elements");
        assert_eq!(attr(tag, "format").as_deref(), Some("appended"));
        let offset: usize = attr(tag, "offset").unwrap().parse().unwrap();
        // The arrays follow each other without gaps.
        assert_eq!(offset, end_of_last, "{tag}");
        let block = &data[offset..];
        let (bytes, used) = if compressed {
            let (nb, bs, last) = (
                u64_at(block, 0) as usize,
                u64_at(block, 1) as usize,
                u64_at(block, 2) as usize,
            );
            let sizes: Vec<usize> = (0..nb).map(|k| u64_at(block, 3 + k) as usize).collect();
            let mut at = 8 * (3 + nb);
            let mut out = Vec::new();
            for (k, &s) in sizes.iter().enumerate() {
                let mut d = flate2::read::ZlibDecoder::new(&block[at..at + s]);
                let mut raw = Vec::new();
                d.read_to_end(&mut raw).unwrap();
                let want = if k + 1 == nb && last != 0 { last } else { bs };
                assert_eq!(raw.len(), want, "block {k} of {tag}");
                out.extend(raw);
                at += s;
            }
            (out, at)
        } else {
            let n = u64_at(block, 0) as usize;
            (block[8..8 + n].to_vec(), 8 + n)
        };
        end_of_last = offset + used;
        arrays.insert(
            attr(tag, "Name").unwrap(),
            Array {
                section: section.clone(),
                ty: attr(tag, "type").unwrap(),
                components: attr(tag, "NumberOfComponents").unwrap().parse().unwrap(),
                bytes,
            },
        );
    }
    assert_eq!(end_of_last, data.len(), "nothing after the last array");
    (n_points, n_cells, arrays)
}

fn f64s(a: &Array) -> Vec<u64> {
    assert_eq!(a.ty, "Float64");
    a.bytes
        .chunks(8)
        .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn i64s(a: &Array) -> Vec<i64> {
    match a.ty.as_str() {
        "Int64" => a
            .bytes
            .chunks(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect(),
        "Int32" => a
            .bytes
            .chunks(4)
            .map(|c| i32::from_le_bytes(c.try_into().unwrap()) as i64)
            .collect(),
        t => panic!("integer array of type {t}"),
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A small xorshift for reproducible awkward reals (all exponents, signs, payloads).
fn reals(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    let mut out: Vec<f64> = (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            f64::from_bits(s)
        })
        .collect();
    let special = [
        0.0,
        -0.0,
        f64::MIN_POSITIVE / 3.0,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::from_bits(0x7ff8_dead_beef_0001),
        1.0 / 3.0,
    ];
    for (k, x) in special.iter().enumerate().take(n) {
        out[k] = *x;
    }
    out
}

fn grid(n_points: usize, seed: u64) -> (VtuWriter, Vec<f64>, Vec<f64>, Vec<i64>) {
    let xyz = reals(3 * n_points, seed);
    let pts: Vec<Vec3> = xyz.chunks(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let mut g = VtuWriter::new(pts);
    let ids: Vec<u32> = (0..n_points as u32 / 3 * 3).collect();
    g.add_cells(CellType::Triangle, &ids).unwrap();
    let scal = reals(n_points, seed + 1);
    g.point_scalars("s", &scal).unwrap();
    let ints: Vec<i64> = (0..g.n_cells() as i64)
        .map(|k| k * 7919 - 3_000_000_000)
        .collect();
    g.cell_data("i", 1, Values::I64(ints.clone())).unwrap();
    (g, xyz, scal, ints)
}

fn bytes_of(g: &VtuWriter, e: VtuEncoding) -> Vec<u8> {
    let mut b = Vec::new();
    g.write_to_with(&mut b, e).unwrap();
    b
}

#[test]
fn binary_and_compressed_arrays_round_trip_bit_for_bit() {
    // Sizes below one block, several blocks with a partial last one, and (block size / 8
    // points: the scalars one full block, the points three) full last blocks.
    for n in [6usize, 5000, 100_000, VTU_BLOCK_SIZE / 8] {
        let (g, xyz, scal, ints) = grid(n, 0x9e37_79b9_7f4a_7c15 ^ n as u64);
        for e in [VtuEncoding::Binary, VtuEncoding::Compressed] {
            let (np, nc, a) = read_appended(&bytes_of(&g, e));
            assert_eq!((np, nc), (n, n / 3));
            assert_eq!(a["Points"].section, "Points");
            assert_eq!(a["Points"].components, 3);
            assert_eq!(f64s(&a["Points"]), bits(&xyz), "{e} n = {n}");
            assert_eq!(f64s(&a["s"]), bits(&scal));
            assert_eq!(a["s"].section, "PointData");
            assert_eq!(i64s(&a["i"]), ints);
            assert_eq!(a["i"].section, "CellData");
            let conn = i64s(&a["connectivity"]);
            assert_eq!(conn, (0..(n / 3 * 3) as i64).collect::<Vec<_>>());
            let offs = i64s(&a["offsets"]);
            assert_eq!(
                offs,
                (1..=(n / 3) as i64).map(|k| 3 * k).collect::<Vec<_>>()
            );
            assert_eq!(a["types"].ty, "UInt8");
            assert!(a["types"].bytes.iter().all(|&t| t == 5));
        }
    }
}

#[test]
fn an_empty_grid_is_written_and_read() {
    let g = VtuWriter::new(Vec::new());
    for e in [VtuEncoding::Binary, VtuEncoding::Compressed] {
        let (np, nc, a) = read_appended(&bytes_of(&g, e));
        assert_eq!((np, nc), (0, 0));
        assert!(a["Points"].bytes.is_empty());
    }
}

#[test]
fn the_same_grid_gives_the_same_bytes() {
    let (g, ..) = grid(20_000, 7);
    for e in [
        VtuEncoding::Ascii,
        VtuEncoding::Binary,
        VtuEncoding::Compressed,
    ] {
        let a = bytes_of(&g, e);
        let b = bytes_of(&g.clone(), e);
        assert_eq!(a, b, "{e}");
        // Through a file as well.
        let dir = std::env::temp_dir().join(format!("ldpm-vtu-det-{}", std::process::id()));
        let p = dir.join(format!("g-{e}.vtu"));
        g.write_with(&p, e).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), a);
        let _ = std::fs::remove_dir_all(&dir);
    }
    // The ASCII encoding is the text writer's.
    let mut text = Vec::new();
    g.write_to(&mut text).unwrap();
    assert_eq!(text, bytes_of(&g, VtuEncoding::Ascii));
}

#[test]
fn compressed_facets_carry_the_ascii_files_values() {
    // A facet grid through both encodings: every array of the ASCII file parses to the bits
    // of the compressed one (the ASCII reals are shortest round-trip).
    let spec = ldpm::specimen::SpecimenSpec::benchmark_prism(40.0, 40.0, 40.0).unwrap();
    let (meso, _) = ldpm::mesostructure::Mesostructure::generate(&spec, 2).unwrap();
    let crack: Vec<f64> = (0..meso.facets.len())
        .map(|k| (k as f64).sqrt() * 1e-3)
        .collect();
    let tr: Vec<Vec3> = meso.facets.iter().map(|f| f.n * f.area).collect();
    let g = facets_grid(
        &meso.facets,
        &[
            ("crack_opening", FacetField::Scalar(&crack)),
            ("traction", FacetField::Vector(&tr)),
        ],
    )
    .unwrap();
    let compressed = bytes_of(&g, VtuEncoding::Compressed);
    let ascii = String::from_utf8(bytes_of(&g, VtuEncoding::Ascii)).unwrap();
    let (np, nc, a) = read_appended(&compressed);
    assert_eq!((np, nc), (3 * meso.facets.len(), meso.facets.len()));
    assert!(
        compressed.len() * 3 < ascii.len(),
        "compressed {} vs ASCII {}",
        compressed.len(),
        ascii.len()
    );
    let mut seen = 0;
    for chunk in ascii.split("<DataArray ").skip(1) {
        let name = attr(&format!(" {chunk}"), "Name").unwrap();
        let body = &chunk[chunk.find('>').unwrap() + 1..chunk.find("</DataArray>").unwrap()];
        let arr = &a[&name];
        match arr.ty.as_str() {
            "Float64" => {
                let want: Vec<u64> = body
                    .split_whitespace()
                    .map(|t| t.parse::<f64>().unwrap().to_bits())
                    .collect();
                assert_eq!(f64s(arr), want, "{name}");
            }
            "UInt8" => {
                let want: Vec<u8> = body
                    .split_whitespace()
                    .map(|t| t.parse().unwrap())
                    .collect();
                assert_eq!(arr.bytes, want, "{name}");
            }
            _ => {
                let want: Vec<i64> = body
                    .split_whitespace()
                    .map(|t| t.parse().unwrap())
                    .collect();
                assert_eq!(i64s(arr), want, "{name}");
            }
        }
        seen += 1;
    }
    assert_eq!(seen, a.len());
    assert_eq!(f64s(&a["crack_opening"]), bits(&crack));
}

#[test]
fn shared_vertices_draw_the_same_triangles() {
    let spec = ldpm::specimen::SpecimenSpec::benchmark_prism(40.0, 40.0, 40.0).unwrap();
    let (meso, _) = ldpm::mesostructure::Mesostructure::generate(&spec, 2).unwrap();
    let damage: Vec<f64> = (0..meso.facets.len()).map(|k| k as f64 / 7.0).collect();
    let fields = [("damage", FacetField::Scalar(&damage))];
    let own = bytes_of(
        &facets_grid(&meso.facets, &fields).unwrap(),
        VtuEncoding::Compressed,
    );
    let shared = bytes_of(
        &facets_grid_shared(&meso.facets, &fields).unwrap(),
        VtuEncoding::Compressed,
    );
    assert!(shared.len() < own.len());
    let (np_own, nc, a) = read_appended(&own);
    let (np, nc_shared, b) = read_appended(&shared);
    assert_eq!(nc, nc_shared);
    assert_eq!(np_own, 3 * nc);
    assert!(np * 4 < np_own, "{np} shared points of {np_own}");
    // Every triangle's corners, through the connectivity, are the facet's vertices, bit for bit.
    let pts = |arr: &BTreeMap<String, Array>| -> Vec<u64> { f64s(&arr["Points"]) };
    let (pa, pb) = (pts(&a), pts(&b));
    let conn = i64s(&b["connectivity"]);
    assert_eq!(conn.len(), 3 * nc);
    for (k, &id) in conn.iter().enumerate() {
        let id = id as usize;
        assert_eq!(&pb[3 * id..3 * id + 3], &pa[3 * k..3 * k + 3], "corner {k}");
    }
    // No point twice, none unused.
    let mut seen = std::collections::HashSet::new();
    for p in pb.chunks(3) {
        assert!(seen.insert(p.to_vec()));
    }
    let mut used = vec![false; np];
    conn.iter().for_each(|&i| used[i as usize] = true);
    assert!(used.iter().all(|&u| u));
    // The cell arrays are the same.
    for (name, arr) in &a {
        if !["Points", "connectivity"].contains(&name.as_str()) {
            assert_eq!(arr.bytes, b[name].bytes, "{name}");
        }
    }
    assert_eq!(a.len(), b.len());
}

#[test]
fn the_bare_facet_grid_is_the_shared_one_without_its_static_data() {
    let spec = ldpm::specimen::SpecimenSpec::benchmark_prism(40.0, 40.0, 40.0).unwrap();
    let (meso, _) = ldpm::mesostructure::Mesostructure::generate(&spec, 2).unwrap();
    let damage: Vec<f64> = (0..meso.facets.len()).map(|k| k as f64 / 7.0).collect();
    let fields = [("damage", FacetField::Scalar(&damage))];
    let full = bytes_of(
        &facets_grid_shared(&meso.facets, &fields).unwrap(),
        VtuEncoding::Compressed,
    );
    let bare = bytes_of(
        &facets_grid_shared_bare(&meso.facets, &fields).unwrap(),
        VtuEncoding::Compressed,
    );
    let (np, nc, a) = read_appended(&full);
    let (np_b, nc_b, b) = read_appended(&bare);
    assert_eq!((np, nc), (np_b, nc_b));
    let names: Vec<&str> = b.keys().map(|k| k.as_str()).collect();
    assert_eq!(
        names,
        ["Points", "connectivity", "damage", "offsets", "types"],
        "{names:?}"
    );
    for (name, arr) in &b {
        assert_eq!(arr.bytes, a[name].bytes, "{name}");
    }
    for s in ["area", "projected_area", "nodes", "tet", "normal"] {
        assert!(a.contains_key(s), "{s}");
    }
    assert!(bare.len() < full.len());
}
