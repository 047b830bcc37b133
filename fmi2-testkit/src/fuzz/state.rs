//! FMU-state handles: get, set, free, serialized size, serialize, deserialize.

use super::*;

impl<'l, M: Model> Fuzzer<'l, M> {
    pub(super) fn gen_handle(&mut self) -> usize {
        let r = self.rng.below(100);
        if r < 55 && !self.live.is_empty() {
            return self.live[self.rng.index(self.live.len())].0;
        }
        if r < 65 {
            return 0;
        }
        if r < 80 && !self.dead.is_empty() {
            // A freed handle, unless the allocator has handed its address out
            // again (then NULL, which every call treats alike): keeps the call
            // stream independent of heap addresses, hence reproducible.
            let stale = self.rng.pick(&self.dead);
            return if self.is_live(stale).is_some() {
                0
            } else {
                stale
            };
        }
        if r < 90 {
            return self.rng.pick(&self.peer_handles);
        }
        let random = self.rng.next_u64() as usize;
        self.rng.pick(&[
            1,
            8,
            0xdead_beef,
            usize::MAX,
            usize::MAX & !7,
            random,
            random & !15,
        ])
    }

    pub(super) fn get_fmu_state(&mut self) -> bool {
        if self.live.len() >= 24 {
            let (h, _) = self.live[self.rng.index(self.live.len())];
            self.free_fmu_state_with(Ptr::Valid, h);
            return true;
        }
        let ptr = self.gen_ptr();
        let existing = if self.rng.chance(50) {
            0
        } else {
            self.gen_handle()
        };
        self.get_fmu_state_with(ptr, existing);
        true
    }

    /// fmi2GetFMUstate; the handle it returned, if any.
    pub(super) fn get_fmu_state_with(&mut self, ptr: Ptr, existing: usize) -> Option<usize> {
        let m = self.sh.machine;
        let exp = if ptr != Ptr::Valid {
            Expect::error("FMUstate pointer is NULL")
        } else if !allowed(F::GetFMUstate, m) {
            Expect::illegal(m)
        } else {
            Expect::OK
        };
        let mut slot: [FmuState; 2] = [existing as FmuState; 2];
        let mis = slot.as_mut_ptr() as *mut u8;
        let p = arg(ptr, slot.as_mut_ptr(), mis);
        let c = self.c();
        // SAFETY: NULL, misaligned (refused) or a writable fmi2FMUstate.
        let code = unsafe { (self.api().get_fmu_state)(c, p) };
        let describe = || {
            format!(
                "fmi2GetFMUstate(state = {ptr:?} -> {existing:#x}) in state {}",
                m.name()
            )
        };
        let got = self.finish(F::GetFMUstate, &exp, code, &describe)?;
        self.adopt_handle(
            F::GetFMUstate,
            got,
            existing,
            slot[0] as usize,
            &describe,
            |this| Snap {
                blob: None,
                ..this.sh.clone()
            },
        )
    }

    /// Checks the handle that fmi2GetFMUstate or fmi2DeSerializeFMUstate
    /// (`f`) wrote over `existing`, and records the state `snap` builds under
    /// it: a refused call must leave the handle alone, an accepted one must
    /// reuse a live `existing` state or return a new non-NULL handle.
    pub(super) fn adopt_handle(
        &mut self,
        f: F,
        got: Status,
        existing: usize,
        handle: usize,
        describe: &dyn Fn() -> String,
        snap: impl FnOnce(&Self) -> Snap,
    ) -> Option<usize> {
        if got != Status::Ok {
            if handle != existing {
                self.effect_violation(
                    f,
                    "a refused call wrote the state pointer".into(),
                    describe(),
                );
            }
            return None;
        }
        let snap = snap(self);
        match self.is_live(existing) {
            Some(i) => {
                if handle != existing {
                    let verb = if f == F::GetFMUstate {
                        "update"
                    } else {
                        "reuse"
                    };
                    self.effect_violation(
                        f,
                        format!(
                            "did not {verb} the given state {existing:#x} but returned {handle:#x}"
                        ),
                        describe(),
                    );
                    return None;
                }
                self.live[i].1 = snap;
            }
            None => {
                if handle == 0 || self.is_live(handle).is_some() {
                    self.effect_violation(
                        f,
                        format!("returned {handle:#x}, which is NULL or already in use"),
                        describe(),
                    );
                    return None;
                }
                self.live.push((handle, snap));
            }
        }
        Some(handle)
    }

    pub(super) fn set_fmu_state(&mut self) -> bool {
        let handle = self.gen_handle();
        let m = self.sh.machine;
        let exp = if !allowed(F::SetFMUstate, m) {
            Expect::illegal(m)
        } else if self.is_live(handle).is_none() {
            Expect::error("was not created by this instance")
        } else {
            Expect::OK
        };
        if self.quiet && exp.accepted() {
            return false;
        }
        self.set_fmu_state_with(handle, exp);
        true
    }

    pub(super) fn set_fmu_state_with(&mut self, handle: usize, exp: Expect) -> bool {
        let m = self.sh.machine;
        let c = self.c();
        // SAFETY: the FMU only compares the handle.
        let code = unsafe { (self.api().set_fmu_state)(c, handle as FmuState) };
        let describe = || format!("fmi2SetFMUstate({handle:#x}) in state {}", m.name());
        if self.finish(F::SetFMUstate, &exp, code, &describe) == Some(Status::Ok) {
            let i = self.is_live(handle).expect("predicted");
            self.sh = Snap {
                blob: None,
                ..self.live[i].1.clone()
            };
            return true;
        }
        false
    }

    pub(super) fn free_fmu_state(&mut self) -> bool {
        let ptr = match self.rng.below(100) {
            0..=4 => Ptr::Null,
            5..=7 => Ptr::Misaligned,
            _ => Ptr::Valid,
        };
        let handle = self.gen_handle();
        self.free_fmu_state_with(ptr, handle);
        true
    }

    pub(super) fn free_fmu_state_with(&mut self, ptr: Ptr, handle: usize) {
        let live = self.is_live(handle);
        let exp = if ptr != Ptr::Valid || handle == 0 || live.is_some() {
            Expect::OK
        } else {
            Expect::error("was not created by this instance")
        };
        let m = self.sh.machine;
        let mut slot: [FmuState; 2] = [handle as FmuState; 2];
        let mis = slot.as_mut_ptr() as *mut u8;
        let p = arg(ptr, slot.as_mut_ptr(), mis);
        let c = self.c();
        // SAFETY: NULL, misaligned (a no-op) or a writable fmi2FMUstate.
        let code = unsafe { (self.api().free_fmu_state)(c, p) };
        let describe = || {
            format!(
                "fmi2FreeFMUstate(state = {ptr:?} -> {handle:#x}) in state {}",
                m.name()
            )
        };
        let Some(got) = self.finish(F::FreeFMUstate, &exp, code, &describe) else {
            return;
        };
        let after = slot[0] as usize;
        match (got, live, ptr) {
            (Status::Ok, Some(i), Ptr::Valid) => {
                if after != 0 {
                    self.effect_violation(
                        F::FreeFMUstate,
                        "did not set the freed state pointer to NULL".into(),
                        describe(),
                    );
                }
                self.live.swap_remove(i);
                self.bury(handle);
            }
            _ => {
                if after != handle {
                    self.effect_violation(
                        F::FreeFMUstate,
                        "changed a state pointer it did not free".into(),
                        describe(),
                    );
                }
            }
        }
    }

    pub(super) fn serialized_size(&mut self) -> bool {
        let ptr = self.gen_ptr();
        let handle = self.gen_handle();
        self.serialized_size_with(ptr, handle);
        true
    }

    pub(super) fn serialized_size_with(&mut self, ptr: Ptr, handle: usize) -> Option<usize> {
        let m = self.sh.machine;
        let live = self.is_live(handle);
        let exp = if ptr != Ptr::Valid {
            Expect::error("size pointer is NULL")
        } else if !allowed(F::SerializedFMUstateSize, m) {
            Expect::illegal(m)
        } else if live.is_none() {
            Expect::error("was not created by this instance")
        } else {
            Expect::OK
        };
        let mut size = [usize::MAX - 3; 2];
        let mis = size.as_mut_ptr() as *mut u8;
        let p = arg(ptr, size.as_mut_ptr(), mis);
        let c = self.c();
        // SAFETY: NULL, misaligned (refused) or a writable size_t.
        let code = unsafe { (self.api().serialized_fmu_state_size)(c, handle as FmuState, p) };
        let describe = || {
            format!(
                "fmi2SerializedFMUstateSize({handle:#x}, size = {ptr:?}) in state {}",
                m.name()
            )
        };
        let got = self.finish(F::SerializedFMUstateSize, &exp, code, &describe)?;
        if got != Status::Ok {
            if size[0] != usize::MAX - 3 {
                self.effect_violation(
                    F::SerializedFMUstateSize,
                    "a refused call wrote the size".into(),
                    describe(),
                );
            }
            return None;
        }
        let n = size[0];
        let known = live.and_then(|i| self.live[i].1.blob.as_ref().map(|b| b.len()));
        if n < 26 || known.is_some_and(|k| k != n) {
            self.effect_violation(
                F::SerializedFMUstateSize,
                format!("size {n}, but the state's blob has {known:?} bytes"),
                describe(),
            );
            return None;
        }
        Some(n)
    }

    pub(super) fn serialize(&mut self) -> bool {
        let handle = self.gen_handle();
        let known =
            if allowed(F::SerializeFMUstate, self.sh.machine) && self.is_live(handle).is_some() {
                match self.serialized_size_with(Ptr::Valid, handle) {
                    Some(n) => Some(n),
                    None => return true, // a violation
                }
            } else {
                None
            };
        let (size, null) = match known {
            Some(n) => match self.rng.below(100) {
                0..=59 => (n, false),
                60..=74 => (n + 1 + self.rng.index(64), false),
                75..=89 => (self.rng.pick(&[0, 1, 26, n / 2, n - 1]), false),
                90..=94 => (self.rng.pick(&ABSURD_SIZES), false),
                _ => (self.rng.pick(&[0, n]), true),
            },
            None => match self.rng.below(100) {
                0..=79 => (self.rng.index(4096), false),
                80..=89 => (self.rng.pick(&ABSURD_SIZES), false),
                _ => (self.rng.pick(&[0, 64]), true),
            },
        };
        self.serialize_with(handle, size, null, known);
        true
    }

    pub(super) fn serialize_with(
        &mut self,
        handle: usize,
        size: usize,
        null: bool,
        known: Option<usize>,
    ) -> Option<Rc<Vec<u8>>> {
        let m = self.sh.machine;
        let live = self.is_live(handle);
        let absurd = too_long(size, 1);
        let exp = if null || absurd {
            Expect::error("serializedState is NULL")
        } else if !allowed(F::SerializeFMUstate, m) {
            Expect::illegal(m)
        } else if live.is_none() {
            Expect::error("was not created by this instance")
        } else if known.is_some_and(|n| size < n) {
            Expect::error("is smaller than")
        } else {
            Expect::OK
        };
        let mut buffer = vec![SENTINEL_BYTE; if absurd || null { 16 } else { size }];
        let p = if null {
            null_mut()
        } else {
            buffer.as_mut_ptr() as *mut c_char
        };
        let c = self.c();
        // SAFETY: NULL, a buffer of `size` bytes, or an absurd size (refused unread).
        let code = unsafe { (self.api().serialize_fmu_state)(c, handle as FmuState, p, size) };
        let describe = || {
            format!(
                "fmi2SerializeFMUstate({handle:#x}, {}, size = {size}) in state {} (blob size {known:?})",
                if null { "NULL" } else { "buffer" },
                m.name()
            )
        };
        let got = self.finish(F::SerializeFMUstate, &exp, code, &describe)?;
        if got != Status::Ok {
            if buffer.iter().any(|&b| b != SENTINEL_BYTE) {
                self.effect_violation(
                    F::SerializeFMUstate,
                    "a refused call wrote into the buffer".into(),
                    describe(),
                );
            }
            return None;
        }
        let n = known.expect("predicted only with a known size");
        if buffer[n..].iter().any(|&b| b != SENTINEL_BYTE) {
            self.effect_violation(
                F::SerializeFMUstate,
                "wrote past the blob size".into(),
                describe(),
            );
            return None;
        }
        buffer.truncate(n);
        if let Err(e) = fmu_state::unframe(&self.guid, M::STATE_VERSION, &buffer) {
            self.effect_violation(
                F::SerializeFMUstate,
                format!("the blob is not a valid frame: {e}"),
                describe(),
            );
            return None;
        }
        let i = live.expect("predicted");
        if let Some(known) = &self.live[i].1.blob {
            if **known != buffer {
                self.effect_violation(
                    F::SerializeFMUstate,
                    "serializing the same state again gave different bytes".into(),
                    describe(),
                );
                return None;
            }
        }
        let blob = Rc::new(buffer);
        self.live[i].1.blob = Some(Rc::clone(&blob));
        let entry = (Rc::clone(&blob), self.live[i].1.clone());
        if self.pool.len() >= 12 {
            let j = self.rng.index(self.pool.len());
            self.pool[j] = entry;
        } else {
            self.pool.push(entry);
        }
        Some(blob)
    }

    pub(super) fn deserialize(&mut self) -> bool {
        let ptr = self.gen_ptr();
        let existing = if self.rng.chance(50) {
            0
        } else {
            self.gen_handle()
        };
        if self.live.len() >= 24 {
            let (h, _) = self.live[self.rng.index(self.live.len())];
            self.free_fmu_state_with(Ptr::Valid, h);
        }
        let blob = self.gen_blob();
        let edited = blob.what.contains("edited");
        let restored = self.deserialize_with(ptr, existing, blob);
        // Restore an accepted edited state at once now and then: the only
        // way into StepFailed, and into Terminated through a blob.
        if let Some(handle) = restored {
            if edited
                && !self.quiet
                && self.rng.chance(50)
                && allowed(F::SetFMUstate, self.sh.machine)
            {
                self.set_fmu_state_with(handle, Expect::OK);
            }
        }
        true
    }

    pub(super) fn deserialize_with(
        &mut self,
        ptr: Ptr,
        existing: usize,
        blob: BlobArg,
    ) -> Option<usize> {
        let m = self.sh.machine;
        let exp = if ptr != Ptr::Valid {
            Expect::error("FMUstate pointer is NULL")
        } else if (blob.null && blob.size > 0) || too_long(blob.size, 1) {
            Expect::error("serializedState is NULL")
        } else if !allowed(F::DeSerializeFMUstate, m) {
            Expect::illegal(m)
        } else if blob.valid.is_none() {
            Expect::error("rejected a")
        } else {
            Expect::OK
        };
        let mut slot: [FmuState; 2] = [existing as FmuState; 2];
        let mis = slot.as_mut_ptr() as *mut u8;
        let p = arg(ptr, slot.as_mut_ptr(), mis);
        let bytes = if blob.null {
            null()
        } else {
            blob.bytes.as_ptr() as *const c_char
        };
        let c = self.c();
        // SAFETY: NULL, or `bytes.len()` readable bytes with size <= len, or an
        // absurd size (refused unread); the state pointer is NULL, misaligned
        // (refused) or writable.
        let code = unsafe { (self.api().deserialize_fmu_state)(c, bytes, blob.size, p) };
        let what = &blob.what;
        let describe = || {
            format!(
                "fmi2DeSerializeFMUstate({what}, size = {}, state = {ptr:?} -> {existing:#x}) in state {}",
                blob.size,
                m.name()
            )
        };
        let got = self.finish(F::DeSerializeFMUstate, &exp, code, &describe)?;
        self.adopt_handle(
            F::DeSerializeFMUstate,
            got,
            existing,
            slot[0] as usize,
            &describe,
            |_| {
                let mut snap = blob.valid.clone().expect("predicted");
                if snap.blob.is_none() {
                    snap.blob = Some(Rc::new(blob.bytes.clone()));
                }
                snap
            },
        )
    }

    /// Take a state (sometimes through serialize + deserialize) and restore
    /// it at once: a no-op for the trajectory, allowed in quiet mode.
    pub(super) fn checkpoint_restore(&mut self) -> bool {
        if !allowed(F::GetFMUstate, self.sh.machine) {
            return false;
        }
        let Some(first) = self.get_fmu_state_with(Ptr::Valid, 0) else {
            return true;
        };
        let mut target = first;
        let mut second = None;
        if self.rng.chance(50) {
            let Some(n) = self.serialized_size_with(Ptr::Valid, first) else {
                return true;
            };
            let Some(blob) = self.serialize_with(first, n, false, Some(n)) else {
                return true;
            };
            let i = self.is_live(first).expect("just taken");
            let arg = BlobArg {
                bytes: blob.to_vec(),
                size: blob.len(),
                null: false,
                valid: Some(self.live[i].1.clone()),
                what: "the blob just serialized".into(),
            };
            match self.deserialize_with(Ptr::Valid, 0, arg) {
                Some(h) => {
                    second = Some(h);
                    target = h;
                }
                None => return true,
            }
        }
        if !self.set_fmu_state_with(target, Expect::OK) {
            return true;
        }
        self.free_fmu_state_with(Ptr::Valid, first);
        if let Some(h) = second {
            if !self.broken {
                self.free_fmu_state_with(Ptr::Valid, h);
            }
        }
        true
    }
}
