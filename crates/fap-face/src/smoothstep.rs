//! The Hermite step that shapes the built-in face and fades the deformer's fields: the one
//! home of `smoothstep` in this crate.

/// 0 below `e0`, 1 above `e1`, and Hermite-smooth between (3t² − 2t³ of the clamped
/// fraction t). `e1` may be below `e0`, for a step that falls.
pub(crate) fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::smoothstep;

    #[test]
    fn smoothstep_is_clamped() {
        assert_eq!(smoothstep(0.0, 2.0, -1.0), 0.0);
        assert_eq!(smoothstep(0.0, 2.0, 3.0), 1.0);
        assert!((smoothstep(0.0, 2.0, 1.0) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn a_reversed_step_falls() {
        assert_eq!(smoothstep(2.0, 0.0, -1.0), 1.0);
        assert_eq!(smoothstep(2.0, 0.0, 3.0), 0.0);
        // 3t² − 2t³ at t = 1/4 is 5/32.
        assert!((smoothstep(2.0, 0.0, 1.5) - 5.0 / 32.0).abs() < 1e-6);
    }
}
