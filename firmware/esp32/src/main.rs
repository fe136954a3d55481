//! The firmware for an ESP32 board: the board's side of `armc_fw_core::app::Board`, nothing
//! more. One source for the ESP32-C3 (feature `esp32c3`, the default) and the Wemos D1 R32's
//! classic ESP32 (feature `esp32`); the pins each uses are in `pins.rs`. Servos on LEDC PWM at
//! 50 Hz, the electromagnet on a GPIO output, the host on UART0 at 115200 baud.
#![no_std]
#![no_main]

mod link;
mod pins;

use armc_fw_core::app::{App, Board};
use armc_fw_core::machine::Config;
use armc_robot::servo::PERIOD_US;
use esp_backtrace as _;
use esp_hal::gpio::{DriveMode, Level, Output, OutputConfig};
use esp_hal::ledc::channel::{self, ChannelHW, ChannelIFace};
use esp_hal::ledc::timer::{self, TimerIFace};
use esp_hal::ledc::{LSGlobalClkSource, Ledc, LowSpeed};
use esp_hal::main;
use esp_hal::time::{Instant, Rate};
use esp_hal::uart::{Config as UartConfig, Uart};
use link::{Link, BAUD};

esp_bootloader_esp_idf::esp_app_desc!();

/// What this build enforces and how it drives its servos: the default description's numbers,
/// `armc_robot::builtin::EEZYBOT_MK2` (a host test pins it to robots/eezybot-mk2.toml). A host
/// refuses a robot whose digest differs from its description's, so another build changes both
/// together.
fn config() -> Config {
    Config::eezybot_mk2()
}

/// 14-bit duty resolution at 50 Hz: one count is 20 ms / 16384 ≈ 1.2 µs.
const DUTY_BITS: u32 = 14;

/// The servo PWM's frequency: one pulse per `PERIOD_US`.
const PWM_HZ: u32 = (1_000_000.0 / PERIOD_US) as u32;

struct EspBoard<'d> {
    link: Link<'d>,
    servos: [channel::Channel<'d, LowSpeed>; 3],
    magnet: Output<'d>,
    start: Instant,
}

impl Board for EspBoard<'_> {
    fn now_ms(&mut self) -> u32 {
        self.start.elapsed().as_millis() as u32
    }
    fn read_byte(&mut self) -> Option<u8> {
        self.link.read_byte()
    }
    fn write(&mut self, bytes: &[u8]) {
        self.link.write(bytes);
    }
    fn set_servo_pulse_us(&mut self, k: usize, us: f64) {
        let duty = (us / PERIOD_US * ((1u32 << DUTY_BITS) as f64)) as u32;
        self.servos[k].set_duty_hw(duty.min((1 << DUTY_BITS) - 1));
    }
    fn set_magnet(&mut self, on: bool) {
        self.magnet.set_level(if on { Level::High } else { Level::Low });
    }
}

#[main]
fn main() -> ! {
    let p = pins::take(esp_hal::init(esp_hal::Config::default()));
    let uart = Uart::new(p.uart, UartConfig::default().with_baudrate(BAUD)).unwrap().with_tx(p.tx).with_rx(p.rx);
    let mut ledc = Ledc::new(p.ledc);
    ledc.set_global_slow_clock(LSGlobalClkSource::APBClk);
    let mut t0 = ledc.timer::<LowSpeed>(timer::Number::Timer0);
    t0.configure(timer::config::Config {
        duty: timer::config::Duty::Duty14Bit,
        clock_source: timer::LSClockSource::APBClk,
        frequency: Rate::from_hz(PWM_HZ),
    })
    .unwrap();
    let [s0, s1, s2] = p.servos;
    let mut servos = [
        ledc.channel(channel::Number::Channel0, s0),
        ledc.channel(channel::Number::Channel1, s1),
        ledc.channel(channel::Number::Channel2, s2),
    ];
    for ch in &mut servos {
        ch.configure(channel::config::Config { timer: &t0, duty_pct: 0, drive_mode: DriveMode::PushPull }).unwrap();
    }
    let magnet = Output::new(p.magnet, Level::Low, OutputConfig::default());
    let mut board = EspBoard { link: Link::new(uart), servos, magnet, start: Instant::now() };
    let mut app = App::new(config(), 0);
    loop {
        app.poll(&mut board);
    }
}
