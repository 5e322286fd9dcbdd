//! The switching functions of the sliding-mode laws (eq. (46), Remark II).

use snakepf::Switching;

#[test]
fn sign_saturation_and_tanh() {
    let sign = Switching::Sign;
    assert_eq!(
        (sign.apply(-3.0), sign.apply(0.0), sign.apply(1e-300)),
        (-1.0, 0.0, 1.0)
    );
    let sat = Switching::Saturation {
        boundary_layer: 0.5,
    };
    assert_eq!(sat.apply(0.25), 0.5, "linear inside the layer");
    assert_eq!(
        (sat.apply(-7.0), sat.apply(0.5), sat.apply(9.0)),
        (-1.0, 1.0, 1.0)
    );
    let tanh = Switching::Tanh {
        boundary_layer: 0.5,
    };
    assert!((tanh.apply(0.5) - 1.0f64.tanh()).abs() < 1e-16);
    for s in [-2.0, -0.1, 0.0, 0.3, 5.0] {
        for law in [sign, sat, tanh] {
            let value = law.apply(s);
            assert!((-1.0..=1.0).contains(&value));
            assert_eq!(law.apply(-s), -value, "odd");
        }
    }
    assert!(!sign.is_continuous() && sat.is_continuous() && tanh.is_continuous());
}

#[test]
fn boundary_layers_must_be_positive_and_name_their_variant() {
    for (law, field) in [
        (
            Switching::Saturation {
                boundary_layer: 0.0,
            },
            "controller.switching.saturation.boundary_layer",
        ),
        (
            Switching::Tanh {
                boundary_layer: f64::NAN,
            },
            "controller.switching.tanh.boundary_layer",
        ),
    ] {
        let error = law.validate().unwrap_err();
        assert_eq!(error.field_path().unwrap().to_string(), field);
    }
    assert!(Switching::Sign.validate().is_ok());
}
