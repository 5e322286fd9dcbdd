//! How scenario documents may spell two kinds of value (serde helpers, no allocation):
//! - an enum variant whose parameters all have defaults, as its bare name
//!   (`switching = "saturation"` for `switching = { saturation = {} }`);
//! - a fixed-length list, with a length error in the user's terms ("3 values, one per joint
//!   for N = 4, got 2") instead of the generic one (a run-time-sized list takes any length,
//!   checked against the robot later), written back as a plain list;
//! - a list of at most a fixed number of entries, stored inline ([`fill_from_seq`]).

use core::fmt;
use core::marker::PhantomData;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U1};
use serde::de::value::{MapAccessDeserializer, MapDeserializer};
use serde::de::{
    self, DeserializeSeed, Deserializer, EnumAccess, IgnoredAny, IntoDeserializer, MapAccess,
    SeqAccess, Unexpected, VariantAccess, Visitor,
};
use serde::{Deserialize, Serialize, Serializer, forward_to_deserialize_any};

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

/// A list of `N − 1` joint values (`J` entries; any number for a run-time `J`, checked
/// against the robot when the scenario is validated).
pub(crate) fn joint_values<'de, De: Deserializer<'de>, J: Dim>(
    deserializer: De,
) -> Result<OVector<f64, J>, De::Error>
where
    DefaultAllocator: Allocator<J>,
{
    deserializer.deserialize_seq(ListOf::<J>(Entries::Joints, PhantomData))
}

/// A list of the `N + 2` generalised coordinates (`D` entries; any number for a run-time `D`).
pub(crate) fn coordinate_values<'de, De: Deserializer<'de>, D: Dim>(
    deserializer: De,
) -> Result<OVector<f64, D>, De::Error>
where
    DefaultAllocator: Allocator<D>,
{
    deserializer.deserialize_seq(ListOf::<D>(Entries::Coordinates, PhantomData))
}

/// A list of numbers written as a plain list, whatever its storage (nalgebra writes a
/// run-time-sized vector as a table of its data and shape).
pub(crate) struct PlainList<'a, L: Dim>(pub(crate) &'a OVector<f64, L>)
where
    DefaultAllocator: Allocator<L>;

impl<L: Dim> Serialize for PlainList<'_, L>
where
    DefaultAllocator: Allocator<L>,
{
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.0.iter())
    }
}

struct ListOf<L>(Entries, PhantomData<L>);

impl<L: Dim> ListOf<L> {
    fn describe(&self, f: &mut fmt::Formatter<'_>, len: usize) -> fmt::Result {
        match self.0 {
            Entries::Joints => write!(f, "{len} values, one per joint for N = {}", len + 1),
            Entries::Coordinates => write!(
                f,
                "{len} values [phi_1 .. phi_{}, theta_N, p_x, p_y] for N = {}",
                len.saturating_sub(3),
                len.saturating_sub(2)
            ),
        }
    }
}

impl<'de, L: Dim> Visitor<'de> for ListOf<L>
where
    DefaultAllocator: Allocator<L>,
{
    type Value = OVector<f64, L>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match L::try_to_usize() {
            Some(len) => {
                f.write_str("a list of ")?;
                self.describe(f, len)
            }
            None => f.write_str("a list of numbers"),
        }
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let Some(len) = L::try_to_usize() else {
            return any_length(seq);
        };
        let mut out = OVector::<f64, L>::zeros_generic(L::from_usize(len), U1);
        let mut count = 0usize;
        while count < len {
            match seq.next_element::<f64>()? {
                Some(value) => out[count] = value,
                None => break,
            }
            count += 1;
        }
        while seq.next_element::<IgnoredAny>()?.is_some() {
            count += 1;
        }
        if count == len {
            Ok(out)
        } else {
            Err(de::Error::custom(LengthMismatch {
                list: self,
                len,
                count,
            }))
        }
    }
}

/// A run-time-sized list: every number given, in order.
#[cfg(feature = "alloc")]
fn any_length<'de, A: SeqAccess<'de>, L: Dim>(mut seq: A) -> Result<OVector<f64, L>, A::Error>
where
    DefaultAllocator: Allocator<L>,
{
    let mut items = alloc::vec::Vec::new();
    while let Some(value) = seq.next_element::<f64>()? {
        items.push(value);
    }
    Ok(OVector::from_iterator_generic(
        L::from_usize(items.len()),
        U1,
        items,
    ))
}

/// Without `alloc` every length is fixed at compile time (only those have storage).
#[cfg(not(feature = "alloc"))]
fn any_length<'de, A: SeqAccess<'de>, L: Dim>(_seq: A) -> Result<OVector<f64, L>, A::Error>
where
    DefaultAllocator: Allocator<L>,
{
    Err(de::Error::custom(
        "a run-time-sized list needs the `alloc` feature",
    ))
}

struct LengthMismatch<L> {
    list: ListOf<L>,
    len: usize,
    count: usize,
}

impl<L: Dim> fmt::Display for LengthMismatch<L> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("expected ")?;
        self.list.describe(f, self.len)?;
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
