//! Table 1: f(zeta_n, zeta_t) of eq. (22) for k_t = k_n, all 441 cells.
//!
//! Tolerance: half a unit of the last printed digit (0.005 for two decimals, 0.05 for the
//! one cell printed with one), plus 1e-9 so that a value exactly on a rounding tie is not
//! decided by the last bit of the floating-point evaluation. One cell is allowed a whole
//! unit: (0.75, 0.15), printed -54.06 where eq. (22) gives -54.0652. There w = 1.4948 sits
//! next to the pole of tan(pi w) at 3/2, df/dw = -pi/cos^2(pi w) is about -1.2e4, and a
//! relative change of 4e-7 in w (seven-digit arithmetic in the paper) moves f by 0.005.

use point_mass_impact::model::formulas::table_function;
use std::path::Path;

struct Cell {
    normal_zeta: f64,
    tangential_zeta: f64,
    text: String,
    restored: bool,
}

fn fixture() -> (Vec<f64>, Vec<Cell>) {
    let text = include_str!("fixtures/table1.txt");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<f64> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .skip(1)
        .map(|c| c.parse().unwrap())
        .collect();
    let mut cells = Vec::new();
    for line in lines {
        let mut it = line.split_whitespace();
        let normal_zeta: f64 = it.next().unwrap().parse().unwrap();
        for (col, raw) in it.enumerate() {
            cells.push(Cell {
                normal_zeta,
                tangential_zeta: header[col],
                text: raw.trim_end_matches('*').to_string(),
                restored: raw.ends_with('*'),
            });
        }
    }
    (header, cells)
}

fn half_unit(text: &str) -> f64 {
    let decimals = text.split('.').nth(1).map_or(0, str::len) as i32;
    0.5 * 10f64.powi(-decimals)
}

#[test]
fn every_cell_matches_eq_22_to_the_printed_digits() {
    let (header, cells) = fixture();
    assert_eq!(header.len(), 21);
    assert_eq!(cells.len(), 441, "21 rows of 21 cells");
    assert_eq!(cells.iter().filter(|c| c.restored).count(), 6);
    let mut worst: f64 = 0.0;
    for c in &cells {
        let printed: f64 = c.text.parse().unwrap();
        let f = table_function(1.0, c.normal_zeta, c.tangential_zeta);
        let near_pole = (c.normal_zeta, c.tangential_zeta) == (0.75, 0.15);
        let tol = if near_pole {
            2.0 * half_unit(&c.text)
        } else {
            half_unit(&c.text) + 1e-9
        };
        assert!(
            (f - printed).abs() <= tol,
            "cell (zeta_n {}, zeta_t {}): printed {}, eq. (22) gives {f:.6}",
            c.normal_zeta,
            c.tangential_zeta,
            c.text
        );
        worst = worst.max((f - printed).abs() / tol);
    }
    assert!(worst <= 1.0);
}

#[test]
fn restored_cells_are_the_ones_model_md_lists() {
    let (_, cells) = fixture();
    let restored: Vec<(f64, f64, f64)> = cells
        .iter()
        .filter(|c| c.restored)
        .map(|c| (c.normal_zeta, c.tangential_zeta, c.text.parse().unwrap()))
        .collect();
    let listed = [
        (0.90, 0.50, 1.77),
        (0.95, 0.90, -2.47),
        (0.99, 0.01, 99.71),
        (0.99, 0.35, 4.79),
        (0.99, 0.55, 1.77),
        (0.99, 0.85, 1.72),
    ];
    assert_eq!(restored, listed);
}

/// The fixture is a faithful transcription: every legible cell of the paper's OCR text
/// (decimal commas read as points) equals the fixture's, and the illegible cells are
/// exactly the restored ones. Skipped, with a note, where `../shared/paper` is absent.
#[test]
fn fixture_matches_the_paper_text() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/paper/nishimura-tangential-damping.txt");
    let Ok(paper) = std::fs::read_to_string(&path) else {
        eprintln!(
            "note: {} not found; transcription check skipped",
            path.display()
        );
        return;
    };
    let (_, cells) = fixture();
    let rows: Vec<&str> = paper
        .lines()
        .filter(|l| l.len() > 5 && l.as_bytes()[0] == b'0' && l.as_bytes()[4] == b'\t')
        .collect();
    assert_eq!(rows.len(), 21);
    let mut k = 0;
    for row in rows {
        let fields: Vec<String> = row
            .split('\t')
            .map(|f| {
                f.trim()
                    .replace("<u>", "")
                    .replace("</u>", "")
                    .replace(',', ".")
            })
            .filter(|f| !f.is_empty())
            .collect();
        assert_eq!(fields.len(), 22);
        for field in &fields[1..] {
            let cell = &cells[k];
            k += 1;
            match field.parse::<f64>() {
                Ok(v) => {
                    assert!(
                        !cell.restored,
                        "cell {} {} is legible",
                        cell.normal_zeta, cell.tangential_zeta
                    );
                    assert_eq!(v, cell.text.parse::<f64>().unwrap());
                }
                Err(_) => assert!(cell.restored, "illegible cell {field} not marked restored"),
            }
        }
    }
}

/// MODEL.md's finding from the table: with k_t = k_n no pair in region (a) gives R_et > 0.
/// MODEL.md (and the paper) add "only in region (c)"; the table's grid also has region (d)
/// cells (large zeta_n, small zeta_t: (0.75, 0.01) has w = 1.512), where eq. (21d) makes
/// R_et > 0 always, and w >= 2 cells ((0.90, 0.01) has w = 2.294, R_et > 0). So the test
/// states what holds: R_et > 0 never in regions (a) or (b), and it does occur in (c).
#[test]
fn with_equal_stiffness_forward_takeoff_never_in_regions_a_or_b() {
    use point_mass_impact::model::formulas::{Region, frequency_ratio, sticking_tangential_ratio};
    let (_, cells) = fixture();
    let (mut forward_in_c, mut forward_in_d, mut in_a) = (0, 0, 0);
    for c in &cells {
        let r = sticking_tangential_ratio(1.0, c.normal_zeta, c.tangential_zeta);
        let region = Region::of(frequency_ratio(1.0, c.normal_zeta, c.tangential_zeta));
        in_a += usize::from(region == Region::A);
        if r > 0.0 {
            assert!(
                !matches!(region, Region::A | Region::B),
                "cell {} {}",
                c.normal_zeta,
                c.tangential_zeta
            );
            forward_in_c += usize::from(region == Region::C);
            forward_in_d += usize::from(region == Region::D);
        }
    }
    assert!(
        in_a > 0 && forward_in_c > 0 && forward_in_d > 0,
        "{in_a} {forward_in_c} {forward_in_d}"
    );
}
