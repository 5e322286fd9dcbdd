//! How scenario documents may spell two kinds of value (serde helpers, no allocation):
//! - an enum variant whose parameters all have defaults, as its bare name
//!   (`switching = "saturation"` for `switching = { saturation = {} }`);
//! - a fixed-length list, with a length error in the user's terms ("3 values, one per joint
//!   for N = 4, got 2") instead of the generic one;
//! - a list of at most a fixed number of entries, stored inline ([`fill_from_seq`]).

use core::fmt;
use core::marker::PhantomData;
use nalgebra::SVector;
use serde::de::value::{MapAccessDeserializer, MapDeserializer};
use serde::de::{
    self, DeserializeSeed, Deserializer, EnumAccess, IgnoredAny, IntoDeserializer, MapAccess,
    SeqAccess, Unexpected, VariantAccess, Visitor,
};
use serde::{Deserialize, forward_to_deserialize_any};

/// Deserializes an externally tagged enum from its tagged form (`{variant = {…}}`) or from the
/// bare variant name, which stands for the variant with every parameter at its default.
pub(crate) fn bare_or_tagged<'de, De, T>(deserializer: De) -> Result<T, De::Error>
where
    De: Deserializer<'de>,
    T: Deserialize<'de>,
{
    deserializer.deserialize_any(BareOrTagged(PhantomData))
}

struct BareOrTagged<T>(PhantomData<T>);

impl<'de, T: Deserialize<'de>> Visitor<'de> for BareOrTagged<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a variant name, or a table with one variant and its parameters")
    }

    fn visit_str<E: de::Error>(self, name: &str) -> Result<T, E> {
        T::deserialize(BareVariant {
            name,
            error: PhantomData,
        })
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::deserialize(MapAccessDeserializer::new(map))
    }
}

/// A variant name presented to a derived enum visitor as that variant with no parameters given.
struct BareVariant<'a, E> {
    name: &'a str,
    error: PhantomData<E>,
}

impl<'de, E: de::Error> Deserializer<'de> for BareVariant<'_, E> {
    type Error = E;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, E> {
        visitor.visit_str(self.name)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, E> {
        visitor.visit_enum(self)
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct identifier
        ignored_any
    }
}

impl<'de, 'a, E: de::Error> EnumAccess<'de> for BareVariant<'a, E> {
    type Error = E;
    type Variant = Self;

    fn variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<(S::Value, Self), E> {
        let name: de::value::StrDeserializer<'a, E> = self.name.into_deserializer();
        Ok((seed.deserialize(name)?, self))
    }
}

impl<'de, E: de::Error> VariantAccess<'de> for BareVariant<'_, E> {
    type Error = E;

    fn unit_variant(self) -> Result<(), E> {
        Ok(())
    }

    /// A variant that holds a table type (`Friction(FrictionAdaptation)`): that table with
    /// every field at its default.
    fn newtype_variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<S::Value, E> {
        seed.deserialize(MapDeserializer::<_, E>::new(core::iter::empty::<((), ())>()))
    }

    fn tuple_variant<V: Visitor<'de>>(self, _len: usize, _visitor: V) -> Result<V::Value, E> {
        Err(E::invalid_type(Unexpected::UnitVariant, &"a table"))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, E> {
        visitor.visit_map(MapDeserializer::<_, E>::new(core::iter::empty::<((), ())>()))
    }
}

/// What the entries of a fixed-length list are, for the length error.
#[derive(Clone, Copy)]
enum Entries {
    /// `N − 1` values, one per joint.
    Joints,
    /// `N + 2` generalised coordinates `[φ_1 … φ_{N−1}, θ_N, p_x, p_y]`.
    Coordinates,
}

/// A list of `N − 1` joint values (`J` entries).
pub(crate) fn joint_values<'de, De: Deserializer<'de>, const J: usize>(
    deserializer: De,
) -> Result<SVector<f64, J>, De::Error> {
    deserializer.deserialize_seq(FixedList::<J>(Entries::Joints))
}

/// A list of the `N + 2` generalised coordinates (`D` entries).
pub(crate) fn coordinate_values<'de, De: Deserializer<'de>, const D: usize>(
    deserializer: De,
) -> Result<SVector<f64, D>, De::Error> {
    deserializer.deserialize_seq(FixedList::<D>(Entries::Coordinates))
}

struct FixedList<const L: usize>(Entries);

impl<const L: usize> FixedList<L> {
    fn describe(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Entries::Joints => write!(f, "{L} values, one per joint for N = {}", L + 1),
            Entries::Coordinates => write!(
                f,
                "{L} values [phi_1 .. phi_{}, theta_N, p_x, p_y] for N = {}",
                L.saturating_sub(3),
                L.saturating_sub(2)
            ),
        }
    }
}

impl<'de, const L: usize> Visitor<'de> for FixedList<L> {
    type Value = SVector<f64, L>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a list of ")?;
        self.describe(f)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = SVector::<f64, L>::zeros();
        let mut count = 0usize;
        while count < L {
            match seq.next_element::<f64>()? {
                Some(value) => out[count] = value,
                None => break,
            }
            count += 1;
        }
        while seq.next_element::<IgnoredAny>()?.is_some() {
            count += 1;
        }
        if count == L {
            Ok(out)
        } else {
            Err(de::Error::custom(LengthMismatch { list: self, count }))
        }
    }
}

struct LengthMismatch<const L: usize> {
    list: FixedList<L>,
    count: usize,
}

impl<const L: usize> fmt::Display for LengthMismatch<L> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("expected ")?;
        self.list.describe(f)?;
        write!(f, ", got {}", self.count)
    }
}

/// Reads the sequence `seq` into `slots`, in order, and returns how many entries it had; a
/// sequence longer than `slots` is an `invalid_length` error saying what was `expected`.
pub(crate) fn fill_from_seq<'de, A: SeqAccess<'de>, T: Deserialize<'de>>(
    mut seq: A,
    slots: &mut [T],
    expected: &dyn de::Expected,
) -> Result<usize, A::Error> {
    let mut len = 0;
    while let Some(item) = seq.next_element::<T>()? {
        let Some(slot) = slots.get_mut(len) else {
            return Err(de::Error::invalid_length(slots.len() + 1, expected));
        };
        *slot = item;
        len += 1;
    }
    Ok(len)
}
