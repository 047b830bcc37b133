//! Sea-state code -> significant wave height (paper Table 2, WMO code).

/// Number of WMO sea-state codes (0..9).
pub const CODES: usize = 10;

/// Representative significant wave height per code, with an override.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeaStateTable {
    /// Hs for codes 0..9, m. Defaults sit inside Table 2's ranges; codes 1, 3
    /// and 4 use the paper's 0.1, 1.0 and 2.0 m (Fig. 7a).
    pub significant_wave_height: [f64; CODES],
    /// Mean current speed for codes 0..9, m/s (about 0.1 / 0.3 /
    /// 0.5 m/s for codes 1 / 3 / 4).
    pub current_speed: [f64; CODES],
    /// Hs to use instead of the table when >= 0, m.
    pub significant_wave_height_override: f64,
    /// Mean current speed to use instead of the table when >= 0, m/s.
    pub current_speed_override: f64,
}

impl Default for SeaStateTable {
    fn default() -> Self {
        SeaStateTable {
            // Table 2 ranges: 0 | 0-0.1 | 0.1-0.5 | 0.5-1.25 | 1.25-2.5 | 2.5-4 | 4-6 | 6-9 | 9-14 | >14
            significant_wave_height: [0.0, 0.1, 0.3, 1.0, 2.0, 3.25, 5.0, 7.5, 11.5, 16.0],
            current_speed: [0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.1, 1.3, 1.5],
            significant_wave_height_override: -1.0,
            current_speed_override: -1.0,
        }
    }
}

impl SeaStateTable {
    /// Hs for `code` (already clamped to 0..9 by the FMU setter).
    pub fn hs(&self, code: i32) -> f64 {
        if self.significant_wave_height_override >= 0.0 {
            self.significant_wave_height_override
        } else {
            self.significant_wave_height[code.clamp(0, 9) as usize]
        }
    }

    /// Mean current speed for `code`, m/s.
    pub fn mean_current(&self, code: i32) -> f64 {
        if self.current_speed_override >= 0.0 {
            self.current_speed_override
        } else {
            self.current_speed[code.clamp(0, 9) as usize]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_values_lie_in_table_2_ranges() {
        let t = SeaStateTable::default();
        let ranges = [
            (0.0, 0.0),
            (0.0, 0.1),
            (0.1, 0.5),
            (0.5, 1.25),
            (1.25, 2.5),
            (2.5, 4.0),
            (4.0, 6.0),
            (6.0, 9.0),
            (9.0, 14.0),
            (14.0, f64::INFINITY),
        ];
        for (code, (lo, hi)) in ranges.iter().enumerate() {
            let hs = t.hs(code as i32);
            assert!(*lo <= hs && hs <= *hi, "code {code}: {hs}");
        }
        assert_eq!((t.hs(1), t.hs(3), t.hs(4)), (0.1, 1.0, 2.0));
    }

    #[test]
    fn override_wins() {
        let t = SeaStateTable {
            significant_wave_height_override: 0.7,
            ..SeaStateTable::default()
        };
        assert_eq!(t.hs(4), 0.7);
    }
}
