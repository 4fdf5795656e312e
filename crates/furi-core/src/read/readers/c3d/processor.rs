//! The three number encodings a C3D file may use, named after the processors that
//! wrote them: Intel (little-endian IEEE), DEC/VAX (little-endian integers, VAX F
//! floats) and SGI/MIPS (big-endian IEEE).

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    /// The processor from byte 4 of the parameter section (83 + type).
    pub(crate) fn from_code(code: u8) -> Option<Processor> {
        match code {
            84 => Some(Processor::Intel),
            85 => Some(Processor::Dec),
            86 => Some(Processor::Mips),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Processor::Intel => "Intel",
            Processor::Dec => "DEC",
            Processor::Mips => "MIPS",
        }
    }

    pub fn i16(self, b: [u8; 2]) -> i16 {
        match self {
            Processor::Mips => i16::from_be_bytes(b),
            Processor::Intel | Processor::Dec => i16::from_le_bytes(b),
        }
    }

    pub fn u16(self, b: [u8; 2]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes(b),
            Processor::Intel | Processor::Dec => u16::from_le_bytes(b),
        }
    }

    pub fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            Processor::Dec => dec_f32(b),
        }
    }
}

/// A VAX F float: the two 16-bit halves are stored high half first, the exponent
/// bias is 128 and the hidden bit stands for 0.5, so the same bits read as IEEE are
/// four times the value.
fn dec_f32(b: [u8; 4]) -> f32 {
    let ieee = f32::from_le_bytes([b[2], b[3], b[0], b[1]]);
    // Exponent 0 is zero on a VAX (IEEE would read a denormal).
    if b[1] & 0x7f == 0 && b[0] & 0x80 == 0 {
        0.0
    } else {
        ieee / 4.0
    }
}

/// Encoders for building test files.
#[cfg(test)]
impl Processor {
    pub(crate) fn encode_f32(self, v: f32) -> [u8; 4] {
        match self {
            Processor::Intel => v.to_le_bytes(),
            Processor::Mips => v.to_be_bytes(),
            Processor::Dec => {
                // Well inside the range, a VAX F float is the IEEE bits of 4 v, halves swapped.
                let b = (v * 4.0).to_le_bytes();
                [b[2], b[3], b[0], b[1]]
            }
        }
    }

    pub(crate) fn encode_i16(self, v: i16) -> [u8; 2] {
        match self {
            Processor::Mips => v.to_be_bytes(),
            Processor::Intel | Processor::Dec => v.to_le_bytes(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_encodings_decode_to_the_same_numbers() {
        for v in [1.0f32, -0.083_333_336, 50.0, 1234.5, -1e-3] {
            assert_eq!(Processor::Intel.f32(v.to_le_bytes()), v);
            assert_eq!(Processor::Mips.f32(v.to_be_bytes()), v);
            assert_eq!(Processor::Dec.f32(Processor::Dec.encode_f32(v)), v);
        }
        assert_eq!(Processor::Dec.f32([0, 0, 0, 0]), 0.0);
        assert_eq!(Processor::Mips.i16([0xff, 0xfe]), -2);
        assert_eq!(Processor::Dec.i16([0xfe, 0xff]), -2);
        assert_eq!(Processor::Intel.u16([0xff, 0xff]), 65535);
        assert_eq!(Processor::from_code(85), Some(Processor::Dec));
        assert_eq!(Processor::from_code(83), None);
    }

    #[test]
    fn a_known_vax_float_decodes() {
        // 1.0 on a VAX is 0x4080 0x0000 (words), stored low byte first.
        assert_eq!(Processor::Dec.f32([0x80, 0x40, 0x00, 0x00]), 1.0);
    }
}
