//! `#[derive(Columns)]`: the dotted paths of every leaf of a type's JSON, in
//! the order of its fields, from the same declaration serde serialises: a
//! sweep's CSV columns are a command's output fields, named once.
//!
//! Written here because no crate does it: serde has no static view of a
//! type's fields, and the tracers built on `Deserialize` (serde-reflection)
//! cannot follow `#[serde(flatten)]`, which the outputs use to extend a
//! result with what a command adds. It reads serde's own attributes: a field
//! `#[serde(flatten)]` contributes its type's columns unprefixed,
//! `#[serde(skip)]` / `#[serde(skip_serializing)]` none, `#[serde(rename =
//! "x")]` renames; `#[columns(skip)]` leaves out a field the JSON has but a
//! sweep's row holds elsewhere (its parameters, which are its inputs). On an
//! enum (serialised as a string) it makes a leaf.

use proc_macro::TokenStream;
use quote::quote;
use syn::{Data, DeriveInput, Fields, LitStr, parse_macro_input};

/// What serde and `#[columns]` say of a field.
#[derive(Default)]
struct FieldAttrs {
    flatten: bool,
    skip: bool,
    rename: Option<String>,
}

fn field_attrs(attrs: &[syn::Attribute]) -> syn::Result<FieldAttrs> {
    let mut f = FieldAttrs::default();
    for attr in attrs {
        if attr.path().is_ident("serde") {
            attr.parse_nested_meta(|m| {
                if m.path.is_ident("flatten") {
                    f.flatten = true;
                } else if m.path.is_ident("skip") || m.path.is_ident("skip_serializing") {
                    f.skip = true;
                } else if m.path.is_ident("rename") {
                    f.rename = Some(m.value()?.parse::<LitStr>()?.value());
                } else if m.input.peek(syn::Token![=]) {
                    // skip_serializing_if, default, with, ...: a value, not a column's
                    m.value()?.parse::<syn::Expr>()?;
                } else if m.input.peek(syn::token::Paren) {
                    let _ = m.input.parse::<proc_macro2::Group>()?;
                }
                Ok(())
            })?;
        } else if attr.path().is_ident("columns") {
            attr.parse_nested_meta(|m| {
                if m.path.is_ident("skip") {
                    f.skip = true;
                    Ok(())
                } else {
                    Err(m.error("expected #[columns(skip)]"))
                }
            })?;
        }
    }
    Ok(f)
}

/// Derives `crate::schema::Columns`.
#[proc_macro_derive(Columns, attributes(columns))]
pub fn derive_columns(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    match expand(&input) {
        Ok(t) => t.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

fn expand(input: &DeriveInput) -> syn::Result<proc_macro2::TokenStream> {
    let name = &input.ident;
    let (imp, ty, wh) = input.generics.split_for_impl();
    let body = match &input.data {
        Data::Enum(_) => quote! { out.push(prefix.to_string()); },
        Data::Struct(s) => {
            let Fields::Named(fields) = &s.fields else {
                return Err(syn::Error::new_spanned(
                    name,
                    "Columns: a struct with named fields, or an enum",
                ));
            };
            let mut steps = Vec::new();
            for field in &fields.named {
                let a = field_attrs(&field.attrs)?;
                if a.skip {
                    continue;
                }
                let t = &field.ty;
                let key = a.rename.unwrap_or_else(|| {
                    field
                        .ident
                        .as_ref()
                        .expect("named")
                        .to_string()
                        .trim_start_matches("r#")
                        .to_string()
                });
                steps.push(if a.flatten {
                    quote! { <#t as crate::schema::Columns>::columns(prefix, out); }
                } else {
                    quote! {
                        <#t as crate::schema::Columns>::columns(
                            &crate::schema::join(prefix, #key), out);
                    }
                });
            }
            quote! { #(#steps)* }
        }
        Data::Union(_) => {
            return Err(syn::Error::new_spanned(name, "Columns: not for unions"));
        }
    };
    Ok(quote! {
        impl #imp crate::schema::Columns for #name #ty #wh {
            fn columns(prefix: &str, out: &mut Vec<String>) {
                #body
            }
        }
    })
}
