//! The Wemos D1 R32 firmware: the board's side of `armc_fw_core::app::Board`, nothing more.
//! Wiring (dissertation §3.1): servos on GPIO 25, 26, 27 (LEDC, 50 Hz), the electromagnet on
//! GPIO 14, the host on UART0 (USB, 115200 baud).
//!
//! Written against esp-hal 1.0's API but not built on the development machine (Xtensa needs
//! Espressif's toolchain): check it against the esp-hal version you install.
#![no_std]
#![no_main]

use armc_fw_core::app::{App, Board};
use armc_fw_core::machine::Config;
use armc_robot::servo::PERIOD_US;
use esp_backtrace as _;
use esp_hal::gpio::{Level, Output, OutputConfig};
use esp_hal::ledc::channel::{self, ChannelIFace};
use esp_hal::ledc::timer::{self, TimerIFace};
use esp_hal::ledc::{LSGlobalClkSource, Ledc, LowSpeed};
use esp_hal::main;
use esp_hal::time::{Instant, Rate};
use esp_hal::uart::{Config as UartConfig, Uart};

/// What this build enforces and how it drives its servos: the default description's numbers,
/// `armc_robot::builtin::EEZYBOT_MK2` (a host test pins it to robots/eezybot-mk2.toml). A host
/// refuses a robot whose digest differs from its description's, so another build changes both
/// together.
fn config() -> Config {
    Config::eezybot_mk2()
}

/// 14-bit duty resolution at 50 Hz: one count is 20 ms / 16384 ≈ 1.2 µs.
const DUTY_BITS: u32 = 14;

struct D1R32<'d> {
    uart: Uart<'d, esp_hal::Blocking>,
    servos: [channel::Channel<'d, LowSpeed>; 3],
    magnet: Output<'d>,
    start: Instant,
}

impl Board for D1R32<'_> {
    fn now_ms(&mut self) -> u32 {
        self.start.elapsed().as_millis() as u32
    }
    fn read_byte(&mut self) -> Option<u8> {
        let mut b = [0u8; 1];
        match self.uart.read_ready() {
            true => self.uart.read(&mut b).ok().filter(|n| *n == 1).map(|_| b[0]),
            false => None,
        }
    }
    fn write(&mut self, bytes: &[u8]) {
        let _ = self.uart.write(bytes);
    }
    fn set_servo_pulse_us(&mut self, k: usize, us: f64) {
        let duty = (us / PERIOD_US * ((1u32 << DUTY_BITS) as f64)) as u32;
        let _ = self.servos[k].set_duty_hw(duty);
    }
    fn set_magnet(&mut self, on: bool) {
        self.magnet.set_level(if on { Level::High } else { Level::Low });
    }
}

#[main]
fn main() -> ! {
    let p = esp_hal::init(esp_hal::Config::default());
    let uart =
        Uart::new(p.UART0, UartConfig::default().with_baudrate(115_200)).unwrap().with_tx(p.GPIO1).with_rx(p.GPIO3);
    let mut ledc = Ledc::new(p.LEDC);
    ledc.set_global_slow_clock(LSGlobalClkSource::APBClk);
    let mut t0 = ledc.timer::<LowSpeed>(timer::Number::Timer0);
    t0.configure(timer::config::Config {
        duty: timer::config::Duty::Duty14Bit,
        clock_source: timer::LSClockSource::APBClk,
        frequency: Rate::from_hz(50),
    })
    .unwrap();
    let mut ch0 = ledc.channel(channel::Number::Channel0, p.GPIO25);
    let mut ch1 = ledc.channel(channel::Number::Channel1, p.GPIO26);
    let mut ch2 = ledc.channel(channel::Number::Channel2, p.GPIO27);
    for ch in [&mut ch0, &mut ch1, &mut ch2] {
        ch.configure(channel::config::Config {
            timer: &t0,
            duty_pct: 0,
            pin_config: channel::config::PinConfig::PushPull,
        })
        .unwrap();
    }
    let magnet = Output::new(p.GPIO14, Level::Low, OutputConfig::default());
    let mut board = D1R32 { uart, servos: [ch0, ch1, ch2], magnet, start: Instant::now() };
    let mut app = App::new(config(), 0);
    loop {
        app.poll(&mut board);
    }
}
