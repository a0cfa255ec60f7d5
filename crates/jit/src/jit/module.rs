//! Owning a `JITModule`: building the host ISA once, declaring, compiling (optionally in
//! parallel) and linking the chunk functions, and freeing the code on drop.

use std::sync::LazyLock;

use cranelift::codegen::control::ControlPlane;
use cranelift::codegen::ir::UserFuncName;
use cranelift::codegen::isa::{OwnedTargetIsa, TargetIsa};
use cranelift::codegen::{Context, settings};
use cranelift::prelude::*;
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module, ModuleReloc, default_libcall_names};
use poincare_cas::Tape;
use rayon::prelude::*;

use super::JitOptions;
use super::lower::{ChunkRole, Import, Imports, lower_chunk};
use super::plan::plan;
use super::symbols::{all_symbols, symbol_arity};
use crate::error::{CraneliftError, JitError};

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

/// The host ISA with the settings of `optimize` (see [`JitOptions::optimize`]).
fn make_isa(optimize: bool) -> Result<OwnedTargetIsa, CraneliftError> {
    let mut flags = settings::builder();
    let set = |f: &mut settings::Builder, k: &str, v: &str| f.set(k, v).map_err(CraneliftError::new);
    set(&mut flags, "use_colocated_libcalls", "false")?;
    set(&mut flags, "is_pic", "false")?;
    // `speed` in both cases: `none` saves little or no compile time and gives slower code.
    set(&mut flags, "opt_level", "speed")?;
    set(&mut flags, "regalloc_algorithm", if optimize { "backtracking" } else { "single_pass" })?;
    // The IR verifier costs almost a fifth of the compile time: debug builds only.
    set(&mut flags, "enable_verifier", if cfg!(debug_assertions) { "true" } else { "false" })?;
    let isa = cranelift_native::builder().map_err(|reason| CraneliftError::new(UnsupportedHost(reason)))?;
    isa.finish(settings::Flags::new(flags)).map_err(CraneliftError::new)
}

/// `cranelift_native`'s reason for not supporting the host, as an error.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct UnsupportedHost(&'static str);

/// Cranelift's refusal of a function, printed in full: the `Display` of its error drops the
/// details (the verifier's list of errors, for one) that its `Debug` shows.
#[derive(Debug, thiserror::Error)]
#[error("{0:?}")]
struct FunctionRefused(cranelift::codegen::CodegenError);

static ISA_OPTIMIZED: LazyLock<Result<OwnedTargetIsa, CraneliftError>> = LazyLock::new(|| make_isa(true));
static ISA_QUICK: LazyLock<Result<OwnedTargetIsa, CraneliftError>> = LazyLock::new(|| make_isa(false));

fn isa(optimize: bool) -> Result<OwnedTargetIsa, JitError> {
    let cell = if optimize { &ISA_OPTIMIZED } else { &ISA_QUICK };
    (**cell).clone().map_err(|source| JitError::Target { source })
}

fn codegen(e: impl std::error::Error + Send + Sync + 'static) -> JitError {
    JitError::Codegen { source: CraneliftError::new(e) }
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

/// Per-thread state reused from one chunk to the next.
struct Worker {
    ctx: Context,
    fctx: FunctionBuilderContext,
}

impl Worker {
    fn new() -> Worker {
        Worker { ctx: Context::new(), fctx: FunctionBuilderContext::new() }
    }

    /// Builds the function `id` with `body` and compiles it to machine code. Touches no
    /// shared state, so chunks run on any thread.
    fn compile(
        &mut self,
        isa: &dyn TargetIsa,
        id: FuncId,
        sig: &Signature,
        body: impl FnOnce(&mut FunctionBuilder),
    ) -> Result<Code, JitError> {
        self.ctx.clear();
        self.ctx.func.signature = sig.clone();
        self.ctx.func.name = UserFuncName::user(0, id.as_u32());
        let mut b = FunctionBuilder::new(&mut self.ctx.func, &mut self.fctx);
        body(&mut b);
        b.seal_all_blocks();
        b.finalize(isa.frontend_config());
        let code = self
            .ctx
            .compile(isa, &mut ControlPlane::default())
            .map_err(|e| codegen(FunctionRefused(e.inner)))?;
        let alignment = u64::from(code.buffer.alignment);
        let bytes = code.code_buffer().to_vec();
        let relocs = code.buffer.relocs().to_vec();
        let relocs = relocs.iter().map(|r| ModuleReloc::from_mach_reloc(r, &self.ctx.func, id)).collect();
        Ok(Code { bytes, alignment, relocs })
    }
}

/// Declares every symbol of [`all_symbols`] in `module`, for chunks to import.
fn declare_imports(module: &mut JITModule, ptr: Type) -> Result<Vec<Import>, JitError> {
    all_symbols()
        .into_iter()
        .map(|(name, _)| {
            let mut signature = module.make_signature();
            if name.starts_with("poincare_call") {
                signature.params.push(AbiParam::new(ptr));
            }
            for _ in 0..symbol_arity(name) {
                signature.params.push(AbiParam::new(types::F64));
            }
            signature.returns.push(AbiParam::new(types::F64));
            let id = module.declare_function(name, Linkage::Import, &signature).map_err(codegen)?;
            Ok(Import { name, id: id.as_u32(), signature })
        })
        .collect()
}

/// Compiles the tape into a new module and returns its entry point.
///
/// Only declaring, defining and linking touch the module; building the IR of each chunk and
/// compiling it to machine code run on the rayon pool when `options.parallel` is set.
pub(crate) fn compile_tape(tape: &Tape, options: &JitOptions) -> Result<Compiled, JitError> {
    let isa = isa(options.optimize)?;
    let mut builder = JITBuilder::with_isa(isa.clone(), default_libcall_names());
    for (name, ptr) in all_symbols() {
        builder.symbol(name, ptr);
    }
    // Owned from the start, so that an error half-way still frees the code defined so far.
    let mut owner = Owner(None);
    let module = owner.0.insert(JITModule::new(builder));
    let ptr = isa.pointer_type();
    let mut sig = module.make_signature();
    for _ in 0..3 {
        sig.params.push(AbiParam::new(ptr));
    }

    let plan = plan(tape, options.chunk_size);
    let n_chunks = plan.chunks.len();
    let chunk_ids = (0..n_chunks)
        .map(|k| module.declare_function(&format!("chunk{k}"), Linkage::Local, &sig).map_err(codegen))
        .collect::<Result<Vec<_>, _>>()?;
    let imports = declare_imports(module, ptr)?;

    let chunk = |w: &mut Worker, k: usize| {
        w.compile(&*isa, chunk_ids[k], &sig, |b| {
            let outputs = (k + 1 == n_chunks).then(|| tape.output_slots());
            let role = ChunkRole { range: plan.chunks[k].clone(), outputs };
            lower_chunk(b, tape, &plan, &role, &mut Imports::new(&imports), ptr);
        })
    };
    let codes: Vec<Code> = if options.parallel && n_chunks > 1 {
        (0..n_chunks).into_par_iter().map_init(Worker::new, chunk).collect::<Result<_, _>>()?
    } else {
        let mut w = Worker::new();
        (0..n_chunks).map(|k| chunk(&mut w, k)).collect::<Result<_, _>>()?
    };
    for (&id, code) in chunk_ids.iter().zip(&codes) {
        module.define_function_bytes(id, code.alignment, &code.bytes, &code.relocs).map_err(codegen)?;
    }
    drop(codes);

    // The entry calls the chunks in order (a single chunk is its own entry).
    let entry = if n_chunks == 1 {
        chunk_ids[0]
    } else {
        let id = module.declare_function("entry", Linkage::Local, &sig).map_err(codegen)?;
        let code = Worker::new().compile(&*isa, id, &sig, |b| {
            let refs: Vec<_> = chunk_ids.iter().map(|&c| module.declare_func_in_func(c, b.func)).collect();
            let block = b.create_block();
            b.append_block_params_for_function_params(block);
            b.switch_to_block(block);
            let params = b.block_params(block).to_vec();
            for r in refs {
                b.ins().call(r, &params);
            }
            b.ins().return_(&[]);
        })?;
        module.define_function_bytes(id, code.alignment, &code.bytes, &code.relocs).map_err(codegen)?;
        id
    };
    module.finalize_definitions().map_err(codegen)?;
    let ptr = module.get_finalized_function(entry);
    // SAFETY: `entry` was defined with the signature `fn(ptr, ptr, ptr)` and no return value.
    let raw = unsafe { std::mem::transmute::<*const u8, RawFn>(ptr) };
    Ok(Compiled { raw, n_chunks, owner })
}
