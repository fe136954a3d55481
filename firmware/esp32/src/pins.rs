//! Which pins each chip uses: the only place that differs between the ESP32-C3 and the D1 R32.
//!
//! | signal | ESP32-C3-DevKitM-1 | Wemos D1 R32 |
//! | --- | --- | --- |
//! | host link (UART0, 115200 baud, via the board's USB bridge) | TX GPIO21, RX GPIO20 | TX GPIO1, RX GPIO3 |
//! | servo 0: j1 | GPIO4 | GPIO25 |
//! | servo 1: j2 | GPIO5 | GPIO26 |
//! | servo 2: φ = j2 + j3 | GPIO6 | GPIO27 |
//! | electromagnet driver | GPIO7 | GPIO14 |
//!
//! On the C3, GPIO 4–7 sit side by side on the DevKitM-1's J3 header and are none of the chip's
//! strapping pins (2, 8, 9), its flash pins (12–17) or its USB pins (18, 19).

use esp_hal::gpio::AnyPin;
use esp_hal::peripherals::{Peripherals, LEDC, UART0};

/// The peripherals the board uses, taken from `esp_hal::init`'s result.
pub struct Parts<'d> {
    pub uart: UART0<'d>,
    pub tx: AnyPin<'d>,
    pub rx: AnyPin<'d>,
    pub ledc: LEDC<'d>,
    /// In the order of `Config::servos`: j1, j2, φ.
    pub servos: [AnyPin<'d>; 3],
    pub magnet: AnyPin<'d>,
}

#[cfg(all(feature = "esp32c3", feature = "esp32"))]
compile_error!("choose one chip: features `esp32c3` (default) and `esp32` exclude each other");

#[cfg(not(any(feature = "esp32c3", feature = "esp32")))]
compile_error!("choose a chip: feature `esp32c3` (the default) or `esp32`");

#[cfg(feature = "esp32c3")]
pub fn take(p: Peripherals) -> Parts<'static> {
    Parts {
        uart: p.UART0,
        tx: p.GPIO21.into(),
        rx: p.GPIO20.into(),
        ledc: p.LEDC,
        servos: [p.GPIO4.into(), p.GPIO5.into(), p.GPIO6.into()],
        magnet: p.GPIO7.into(),
    }
}

#[cfg(feature = "esp32")]
pub fn take(p: Peripherals) -> Parts<'static> {
    Parts {
        uart: p.UART0,
        tx: p.GPIO1.into(),
        rx: p.GPIO3.into(),
        ledc: p.LEDC,
        servos: [p.GPIO25.into(), p.GPIO26.into(), p.GPIO27.into()],
        magnet: p.GPIO14.into(),
    }
}
