//! Owning a `JITModule`: building the host ISA once, declaring, compiling (optionally in
//! parallel) and linking the chunk functions, and freeing the code on drop.

use std::sync::LazyLock;

use cranelift::codegen::control::ControlPlane;
use cranelift::codegen::ir::{Function, UserFuncName};
use cranelift::codegen::isa::OwnedTargetIsa;
use cranelift::codegen::{Context, settings};
use cranelift::prelude::*;
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module, ModuleReloc, default_libcall_names};
use poincare_cas::Tape;
use rayon::prelude::*;
use rustc_hash::FxHashMap;

use super::JitOptions;
use super::lower::{ChunkRole, Imports, lower_chunk, plan};
use super::symbols::{all_symbols, symbol_arity};
use crate::error::JitError;

/// The entry point of compiled code: `fn(inputs, out, scratch)`.
pub type RawFn = unsafe extern "C" fn(*const f64, *mut f64, *mut f64);

/// Owns the JIT module; its code is freed on drop.
pub(crate) struct Owner(Option<JITModule>);

// SAFETY: after linking, the module is never used again except by `Drop`, which has exclusive
// access; the code it owns is immutable and may run on any thread.
unsafe impl Send for Owner {}
// SAFETY: `&Owner` gives no access to the module at all.
unsafe impl Sync for Owner {}

impl Drop for Owner {
    fn drop(&mut self) {
        if let Some(m) = self.0.take() {
            // SAFETY: the owner is dropped with the last `JitFunction` clone, so no function
            // pointer into this module can be called any more.
            unsafe { m.free_memory() };
        }
    }
}

fn make_isa(optimize: bool) -> Result<OwnedTargetIsa, String> {
    let mut flags = settings::builder();
    let set = |f: &mut settings::Builder, k: &str, v: &str| f.set(k, v).map_err(|e| e.to_string());
    set(&mut flags, "use_colocated_libcalls", "false")?;
    set(&mut flags, "is_pic", "false")?;
    set(&mut flags, "opt_level", if optimize { "speed" } else { "none" })?;
    let isa = cranelift_native::builder().map_err(|m| m.to_string())?;
    isa.finish(settings::Flags::new(flags)).map_err(|e| e.to_string())
}

static ISA_FAST: LazyLock<Result<OwnedTargetIsa, String>> = LazyLock::new(|| make_isa(true));
static ISA_PLAIN: LazyLock<Result<OwnedTargetIsa, String>> = LazyLock::new(|| make_isa(false));

fn isa(optimize: bool) -> Result<OwnedTargetIsa, JitError> {
    let cell = if optimize { &ISA_FAST } else { &ISA_PLAIN };
    (**cell).clone().map_err(|message| JitError::Target { message })
}

fn codegen(e: impl std::fmt::Display) -> JitError {
    JitError::Codegen { message: e.to_string() }
}

/// The result of [`compile_tape`].
pub(crate) struct Compiled {
    pub raw: RawFn,
    pub n_chunks: usize,
    pub owner: Owner,
}

/// One chunk after compilation, ready to be linked.
struct Code {
    bytes: Vec<u8>,
    alignment: u64,
    relocs: Vec<ModuleReloc>,
}

/// Compiles the tape into a new module and returns its entry point.
pub(crate) fn compile_tape(tape: &Tape, options: &JitOptions) -> Result<Compiled, JitError> {
    let isa = isa(options.optimize)?;
    let mut builder = JITBuilder::with_isa(isa.clone(), default_libcall_names());
    for (name, ptr) in all_symbols() {
        builder.symbol(name, ptr);
    }
    let mut module = JITModule::new(builder);
    let ptr = module.target_config().pointer_type();
    let mut sig = module.make_signature();
    for _ in 0..3 {
        sig.params.push(AbiParam::new(ptr));
    }

    let plan = plan(tape, options.chunk_size);
    let n_chunks = plan.chunks.len();
    let mut chunk_ids = Vec::with_capacity(n_chunks);
    for k in 0..n_chunks {
        let id = module.declare_function(&format!("chunk{k}"), Linkage::Local, &sig).map_err(codegen)?;
        chunk_ids.push(id);
    }

    // Lowering needs the module (to declare imports) and runs in order; it is cheap.
    let mut declared: FxHashMap<&'static str, FuncId> = FxHashMap::default();
    let mut decl_error = None;
    let mut contexts = Vec::with_capacity(n_chunks + 1);
    let mut fctx = FunctionBuilderContext::new();
    for (k, range) in plan.chunks.iter().enumerate() {
        let mut ctx = module.make_context();
        ctx.func.signature = sig.clone();
        ctx.func.name = UserFuncName::user(0, chunk_ids[k].as_u32());
        {
            let mut import = |name: &'static str, func: &mut Function| {
                let id = match declared.get(name) {
                    Some(&id) => id,
                    None => {
                        let mut s = module.make_signature();
                        if name.starts_with("poincare_call") {
                            s.params.push(AbiParam::new(ptr));
                        }
                        for _ in 0..symbol_arity(name) {
                            s.params.push(AbiParam::new(types::F64));
                        }
                        s.returns.push(AbiParam::new(types::F64));
                        let id = match module.declare_function(name, Linkage::Import, &s) {
                            Ok(id) => id,
                            Err(e) => {
                                decl_error.get_or_insert(codegen(e));
                                // A placeholder keeps lowering going; the error is returned below.
                                chunk_ids[0]
                            }
                        };
                        declared.insert(name, id);
                        id
                    }
                };
                module.declare_func_in_func(id, func)
            };
            let mut imports = Imports::new(&mut import);
            let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
            let outputs = (k + 1 == n_chunks).then(|| tape.output_slots());
            lower_chunk(&mut b, tape, &plan, &ChunkRole { range: range.clone(), outputs }, &mut imports, ptr);
            b.seal_all_blocks();
            b.finalize(module.target_config());
        }
        contexts.push((chunk_ids[k], ctx));
    }
    if let Some(e) = decl_error {
        return Err(e);
    }

    // The entry calls the chunks in order (a single chunk is its own entry).
    let entry = if n_chunks == 1 {
        chunk_ids[0]
    } else {
        let id = module.declare_function("entry", Linkage::Local, &sig).map_err(codegen)?;
        let mut ctx = module.make_context();
        ctx.func.signature = sig.clone();
        ctx.func.name = UserFuncName::user(0, id.as_u32());
        let refs: Vec<_> = chunk_ids.iter().map(|&c| module.declare_func_in_func(c, &mut ctx.func)).collect();
        let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
        let block = b.create_block();
        b.append_block_params_for_function_params(block);
        b.switch_to_block(block);
        let params = b.block_params(block).to_vec();
        for r in refs {
            b.ins().call(r, &params);
        }
        b.ins().return_(&[]);
        b.seal_all_blocks();
        b.finalize(module.target_config());
        contexts.push((id, ctx));
        id
    };

    let compile_one = |(id, ctx): &mut (FuncId, Context)| -> Result<Code, JitError> {
        let code = ctx
            .compile(&*isa, &mut ControlPlane::default())
            .map_err(|e| codegen(format!("{:?}", e.inner)))?;
        let alignment = u64::from(code.buffer.alignment);
        let bytes = code.code_buffer().to_vec();
        let relocs = code.buffer.relocs().to_vec();
        let relocs = relocs.iter().map(|r| ModuleReloc::from_mach_reloc(r, &ctx.func, *id)).collect();
        Ok(Code { bytes, alignment, relocs })
    };
    let codes: Vec<Code> = if options.parallel && contexts.len() > 1 {
        contexts.par_iter_mut().map(compile_one).collect::<Result<_, _>>()?
    } else {
        contexts.iter_mut().map(compile_one).collect::<Result<_, _>>()?
    };
    for ((id, _), code) in contexts.iter().zip(&codes) {
        module.define_function_bytes(*id, code.alignment, &code.bytes, &code.relocs).map_err(codegen)?;
    }
    module.finalize_definitions().map_err(codegen)?;
    let ptr = module.get_finalized_function(entry);
    // SAFETY: `entry` was defined with the signature `fn(ptr, ptr, ptr)` and no return value.
    let raw = unsafe { std::mem::transmute::<*const u8, RawFn>(ptr) };
    Ok(Compiled { raw, n_chunks, owner: Owner(Some(module)) })
}
